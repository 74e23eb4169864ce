"""The CG figures draw from the stage's files (synthetic DEM run) without error and produce PNGs."""
from types import SimpleNamespace

import numpy as np
from cg_synth import make_dem_outputs
from coarse_grain.settings import CGSettings
from coarse_grain.stage import run_files
from pipeline.figures import cg as fig


def test_cg_figures_from_stage_outputs(tmp_path):
    make_dem_outputs(tmp_path / "dem", n=800, n_periods=1)
    run_files(CGSettings(n_periods=1), tmp_path / "cg", tmp_path / "dem" / "particles.h5",
              tmp_path / "dem" / "throughput.h5")
    scene = SimpleNamespace(name="synthetic", fidelity="test",
                            device=SimpleNamespace(rolls=SimpleNamespace(width=0.038)))
    for name in ("fig3_7", "fig3_8", "fig3_9", "fig3_10", "fig3_11"):
        out = tmp_path / "figures" / f"{name}.png"
        getattr(fig, name)(scene, tmp_path, out)
        assert out.stat().st_size > 10_000
        assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
