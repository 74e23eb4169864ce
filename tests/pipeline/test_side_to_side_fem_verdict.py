"""The side-to-side verdict through a real FEM run on the tiny scene: fig3_15's A − B panels and report.md's
"Against the thesis" paragraph are drawn from the run's metrics, and "resolved / not resolved" follows the harmonic
test (fem/side_to_side.py).

The tiny scene's FEM (``fem.stage.run``) is fed a synthetic harmonic inlet file written with the inlet_fields
contract, with G = 2 jackknife replicates (the least ``fem.noise_band`` takes) that scatter by 2 % of the mean
momentum, independently at every node and coefficient (centred, so that their mean is the fit, as a delete-a-group
jackknife's is). The mean speed U is the mass balance's for a ribbon density of 0.6, ρ_in U A_z1 = 0.6 δ w_R ω_R R.

- pattern: u_z = U (1 − a sin(ω_S t) 2x/w_R), a = 0.3: more feed on the x < 0 side (A) in the first half of T_S,
  on x > 0 (B) in the second: the ribbon's A − B must have a *resolved* first harmonic;
- uniform: u_z = U with the same replicate noise: A − B must be *not resolved* (a zero band would call its
  round-off harmonic resolved, an unbounded one the pattern not).

Each case runs 2 screw periods (the first fills the nip, the second is the one the harmonic test takes) on the
scene's 4 mm mesh at T_S/24, plus the G replicate runs of the noise band.
"""
import math
from pathlib import Path

import h5py  # noqa: F401  -- before dolfinx: the dolfinx wheel's HDF5 breaks a later h5py import
import numpy as np
import pytest
import yaml
from matplotlib.figure import Figure
from scipy import stats

import pipeline.figures as F
from fem.side_to_side import verdict
from fem.stage import run as fem_run
from pipeline.contracts.inlet_fields import InletFields, InletHarmonics, write_inlet_fields
from pipeline.report import write_report
from pipeline.scene import parse_scene

pytestmark = pytest.mark.slow      # six FEM runs of the tiny nip

ROOT = Path(__file__).resolve().parents[2]
G = 2               # jackknife replicates: the least the noise band takes
NOISE = 0.02        # replicate scatter over the mean momentum
PATTERN = 0.3       # side-to-side amplitude a of the pattern case
CASES = {"pattern": PATTERN, "uniform": 0.0}


def tiny_scene():
    text = (ROOT / "scenes" / "tiny.yaml").read_text()
    data = yaml.safe_load(text)
    data["cg"]["noise_groups"] = G
    data["fem"].update(noise_band=True, n_periods=2.0)
    return parse_scene(data, "tiny.yaml", text)


def inlet_file(path, scene, a: float, seed: int = 5):
    """inlet_fields.h5 on the plane z1: the first-order harmonic fit u_z = U (1 − a sin(ω_S t) 2x/w_R) at the
    tiny scene's inlet density, with G noisy replicates; the phase snapshots are the fit at 12 phases."""
    dev = scene.device
    T, w, h = dev.screw.period, dev.rolls.width, dev.chamber.width / 2     # z1 lies in the chamber (z1 < z2)
    rho0 = scene.fem.inlet_density * scene.particles.density
    U = 0.6 * dev.rolls.gap_fem * w * dev.rolls.omega * dev.rolls.diameter / 2 / (scene.fem.inlet_density * 2 * h * w)
    x, y = np.linspace(-w / 2, w / 2, 7), np.linspace(-h, h, 5)
    shape = (len(y), len(x))
    rho = np.zeros((3,) + shape)                 # coefficients [a0, cos, sin]
    rho[0] = rho0
    mom = np.zeros((3,) + shape + (3,))
    mom[0, ..., 2] = rho0 * U
    mom[2, ..., 2] = -rho0 * U * a * (2 * x / w)[None, :]
    noise = np.random.default_rng(seed).standard_normal((G, 3) + shape) * NOISE * rho0 * U
    rep_mom = np.repeat(mom[None], G, axis=0)
    rep_mom[..., 2] += noise - noise.mean(axis=0)
    phases = np.arange(12) * T / 12
    basis = np.array([[1.0, math.cos(2 * math.pi * t / T), math.sin(2 * math.pi * t / T)] for t in phases])
    md, mm = np.tensordot(basis, rho, 1), np.tensordot(basis, mom, 1)
    zero = np.zeros_like(mom)
    fit = InletHarmonics(order=1, omega=2 * math.pi / T, n_blocks=3, alpha=0.05, mask_density=0.5 * rho0,
                         mass_density=rho, momentum_density=mom, volume_fraction=rho / scene.particles.density,
                         count=np.full_like(rho, 10.0), velocity=mom / rho0, mass_density_stderr=np.zeros_like(rho),
                         momentum_density_stderr=zero, velocity_stderr=zero, velocity_p_value=np.ones(shape + (3,)),
                         velocity_resolved=np.zeros(shape + (3,), bool),
                         replicates_mass_density=np.repeat(rho[None], G, axis=0), replicates_momentum_density=rep_mom)
    write_inlet_fields(path, InletFields(
        x=x, y=y, z_plane=dev.planes.z1, period=T, phase_times=phases, mass_density=md, momentum_density=mm,
        velocity=mm / md[..., None], mask=np.ones(md.shape, bool), volume_fraction=md / scene.particles.density,
        count=np.full(md.shape, 10.0), n_periods=2, phase_method="harmonic", harmonic=fit))


@pytest.fixture(scope="module", params=list(CASES))
def run(request, tmp_path_factory):
    """(case, scene, results root, FEM metrics) of one case's FEM run."""
    scene = tiny_scene()
    root = tmp_path_factory.mktemp(request.param)
    inlet_file(root / "inlet_fields.h5", scene, CASES[request.param])
    return request.param, scene, root, fem_run(scene, root / "fem", inlet=root / "inlet_fields.h5")


def test_verdict_follows_the_harmonic_test(run):
    case, _, _, m = run
    side = m["side_to_side"]
    for q in ("density", "pressure"):
        assert side[q]["replicates"] == G
        assert side[q]["amplitude_resolved"] is (case == "pattern"), (q, side[q])
        assert side[q]["amplitude_half_width"] > 0                 # the replicates' noise made a band


def _jackknife_half_width(reps, level=0.95):
    r = np.asarray(reps, float)
    return stats.t.ppf(0.5 + level / 2, G - 1) * np.sqrt((G - 1) / G * np.sum((r - r.mean(axis=0)) ** 2, axis=0))


def _band_half_width(collection, times):
    """The half-width of a fill_between band at each of ``times``, from its polygon."""
    v = collection.get_paths()[0].vertices
    return np.array([np.ptp(v[np.isclose(v[:, 0], t, rtol=0, atol=1e-9), 1]) / 2 for t in times])


def test_fig3_15_difference_panel_is_drawn_from_the_metrics(run, monkeypatch):
    case, scene, root, m = run
    drawn, save = [], Figure.savefig

    def keep(fig, *a, **k):
        drawn.append(fig)
        return save(fig, *a, **k)

    monkeypatch.setattr(Figure, "savefig", keep)
    F.make_one("fig3_15", scene, root)
    diffs = [a for a in drawn[0].axes if a.get_title().startswith("A − B")]
    assert len(diffs) == 2
    band, side = m["noise_band"], m["side_to_side"]
    tb = np.asarray(band["times_s"])
    for ax, q, sc in zip(diffs, ("density", "pressure"), (1.0, 1e-6)):       # rows: density, then pressure in MPa
        word = verdict(side[q])
        assert word == ("resolved" if case == "pattern" else "not resolved")
        assert ax.get_title().endswith(f": {word}") and f"A₁ = {sc * side[q]['amplitude']:.3g}" in ax.get_title()
        fill = next(c for c in ax.collections if c.get_label() == "95 % band, DEM noise")
        want = sc * _jackknife_half_width(np.subtract(band[f"{q}_A_replicates"], band[f"{q}_B_replicates"]))
        np.testing.assert_allclose(_band_half_width(fill, tb), want, rtol=1e-6, atol=1e-12 * np.max(want))
        assert np.max(want) > 0
    traces = [a for a in drawn[0].axes if any(c.get_label().startswith("A: 95 % band") for c in a.collections)]
    assert len(traces) == 2
    for ax, q, sc in zip(traces, ("density", "pressure"), (1.0, 1e-6)):
        fill = next(c for c in ax.collections if c.get_label().startswith("A: 95 % band"))
        np.testing.assert_allclose(_band_half_width(fill, tb), sc * np.asarray(band[f"{q}_A_half_width"]),
                                   rtol=1e-6, atol=1e-12)


def test_report_paragraph_follows_the_verdict(run):
    case, scene, root, m = run
    text = write_report(scene, root).read_text()
    para = text.split("## Against the thesis (chapter 3.5.2)", 1)[1].split("\n## ", 1)[0]
    d = m["side_to_side"]["density"]
    want = "agrees" if case == "pattern" else "not resolved"
    assert f"denser than the other\": {want} — ρ_A − ρ_B has mean {d['mean_difference']:+.3g}" in para
    amp = f"A₁ = {d['amplitude']:.3g} ± {d['amplitude_half_width']:.2g}"
    assert f"{amp} at φ₁ = {d['phase_rad']:+.2f} rad" in para
