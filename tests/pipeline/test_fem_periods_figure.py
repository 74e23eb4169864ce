"""The fem_periods figure: drawn from metrics.json's period_budget; a missing or malformed budget is a clear
LookupError (make_all reports the figure as not made), not a crash."""
import json
from pathlib import Path

import pytest

import pipeline.figures as F
from pipeline.scene import load_scene

SCENE = Path(__file__).resolve().parents[2] / "scenes" / "tiny.yaml"


def _budget(n):
    # a nip filling towards its periodic state: storage halves each period, outflow + storage + clip = inflow
    out = []
    for k in range(1, n + 1):
        s = 0.6 * 0.5 ** (k - 1) if k > 1 else None
        out.append({"period": k, "t_start_s": 0.3 * (k - 1), "t_end_s": 0.3 * k,
                    "outflow_over_inflow": 1 - (s or 0.6) - 0.002, "storage_over_inflow": s,
                    "clipped_over_inflow": 0.002, "ribbon_density_mean": 0.6 - 0.3 * 0.5 ** k,
                    "peak_pressure_Pa": 8e6 * (1 - 0.5 ** k)})
    return out


def _root(tmp_path, metrics):
    (tmp_path / "fem").mkdir()
    (tmp_path / "fem" / "metrics.json").write_text(metrics if isinstance(metrics, str) else json.dumps(metrics))
    return tmp_path


def test_period_budget_figure_is_drawn(tmp_path):
    root = _root(tmp_path, {"period_budget": _budget(8)})
    out = F.make_one("fem_periods", load_scene(SCENE), root)
    assert out == root / "figures" / "fem_periods.png" and out.stat().st_size > 10_000
    assert not list((root / "figures").glob(".*tmp*"))          # no half-written file left


@pytest.mark.parametrize("metrics", ["{not json", {"period_budget": []}, {"period_budget": [{"x": 1}]}, {}])
def test_missing_or_malformed_budget_is_a_lookup_error(tmp_path, metrics):
    root = _root(tmp_path, metrics)
    with pytest.raises(LookupError, match="period_budget"):
        F.make_one("fem_periods", load_scene(SCENE), root)
    assert not (root / "figures" / "fem_periods.png").exists()
