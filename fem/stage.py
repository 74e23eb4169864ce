"""FEM stage: scene + inlet fields -> nip.h5, fields (velocity.bp VTX; density and pressure fields.xdmf), metrics.json.

``run(scene, outdir, inlet=None) -> metrics``: ``inlet`` is the path of ``inlet_fields.h5`` (CG stage) or None for a
uniform inlet (``effects.fem.inlet: uniform``).  The numerical core takes a :class:`FEMSettings` record; the only
scene-aware code is :func:`settings_from_scene`.  Results are identical on any number of MPI ranks; files are written
on rank 0.

:func:`preflight` runs every check the stage makes before its work that needs no DEM output: the scene's FEM
feasibility (the settings' ranges, the density ceiling above the inlet density) and, for a uniform inlet, the overfeed
estimate. ``run`` calls it first and ``rollcomp check`` calls it too; its messages name scene keys.
"""
from __future__ import annotations

import json
import math
import os
import re
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path

import h5py  # noqa: F401  -- before dolfinx: the dolfinx wheel's HDF5 breaks a later h5py import
import numpy as np

from fem.flow.settings import _RANGES, SCENE_DEVICE, SCENE_FEM, FlowSettings
from meshes.nip_mesh import NipGeometry, NipMeshParams

__all__ = ["FEMSettings", "settings_from_scene", "preflight", "run", "run_settings", "uniform_inlet",
           "periodic_inlet", "FEMInputError", "SCENE_KEYS"]


class FEMInputError(ValueError):
    """A FEM stage input is out of range; ``problems`` lists one message per problem."""

    def __init__(self, *problems: str):
        self.problems = list(problems)
        super().__init__("; ".join(self.problems))


RATE0_REL_MIN = 3e-2     # smallest ε̇_0 / ε̇_ref the scene adaptor passes on (see docs/fem-flow.md)
PERIODIC_RUN = 2         # consecutive periods that must meet the periodic criterion
PERIODIC_MIN_PERIODS = PERIODIC_RUN + 1   # the first period has no recorded start, so no budget

#: names of FlowSettings, FEMSettings, NipGeometry and NipMeshParams that are not a key of the scene's fem section ->
#: the scene keys they are made from (every other name is the fem key of that name)
SCENE_KEYS = {
    "omega_roll": "device.rolls.omega_rpm", "dt": "fem.steps_per_period", "period": "device.screw.omega_rpm",
    "t_end": "fem.n_periods", "t_max": "fem.max_periods", "z_cg": "device.planes.z1", "d_roll": "device.rolls.diameter",
    "w_roll": "device.rolls.width", "gap": "device.rolls.gap_fem", "w_chamber": "device.chamber.width",
    "z_in": "device.planes.z1", "z_gap": "device.planes.z4", "n_z": "fem.mesh.size", "n_y": "fem.mesh.refinement",
    "n_x": "fem.mesh.size", "cell": "fem.mesh.cell",
}
_NAME = re.compile(r"\b(?:(FlowSettings|FEMSettings|NipGeometry|NipMeshParams)\.)?(\w+)\b")


def _scene_message(msg: str) -> str:
    """An internal settings message with each settings name replaced by its scene key (a bare name only if it has an
    underscore, so that words such as "gap" stay words)."""
    def sub(m):
        name = m.group(2)
        key = SCENE_KEYS.get(name) or (f"fem.{name}" if name in type(SCENE_FEM).model_fields else None)
        return key if key and (m.group(1) or "_" in m.group(2)) else m.group(0)
    msg = _NAME.sub(sub, msg)
    m = re.match(r"([\w.]+) = (.+?):? (must|allowed|at least)(.*)$", msg, re.S)
    return f"{m.group(1)}: got {m.group(2)}; {m.group(3)}{m.group(4)}" if m else msg


def _gap_angle_floor(scene) -> float:
    """The smallest inlet roll angle [rad] that leaves 4 element lengths fem.mesh.size between inlet and gap."""
    R = scene.device.rolls.diameter / 2
    return math.asin(min(4 * scene.fem.mesh.size / R, 1.0))


def _scene_problems(scene) -> list[str]:
    """The scene values the FEM settings refuse, in the scene's keys and units (ranges of fem/flow/settings.py and
    FEMSettings that are narrower than the scene schema's)."""

    dev, fs, eff = scene.device, scene.fem, scene.effects.fem
    out = []
    lo, hi = _RANGES["omega_roll"][:2]
    if not lo <= dev.rolls.omega <= hi:
        out.append(f"device.rolls.omega_rpm: got {dev.rolls.omega_rpm!r}; the FEM needs turning rolls, allowed "
                   f"{lo * 60 / (2 * math.pi):.3g} ... {hi * 60 / (2 * math.pi):.4g} rpm")
    for key, on in (("roll_friction", eff.roll_friction), ("seal_friction", eff.seal_friction)):
        lo, hi = _RANGES["roll_friction"][:2]
        if on == "coulomb" and not lo <= getattr(fs, key) <= hi:
            out.append(f"fem.{key}: got {getattr(fs, key)!r}; the FEM allows {lo} ... {hi} (Coulomb μ)")
    lo, hi = _RANGES["inlet_density"][:2]
    floor = FlowSettings.density_floor
    if not max(lo, floor) < fs.inlet_density <= hi:
        out.append(f"fem.inlet_density: got {fs.inlet_density!r}; the FEM allows above {max(lo, floor)} (its lower "
                   f"density clip) up to {hi}")
    if not fs.density_ceiling > fs.inlet_density:
        out.append(f"fem.density_ceiling: got {fs.density_ceiling!r}; must exceed fem.inlet_density = "
                   f"{fs.inlet_density!r} (the powder enters at the inlet density and is only compacted)")
    period = dev.screw.period
    dt = period / fs.steps_per_period
    lo, hi = _RANGES["dt"][:2]
    if not lo <= dt <= hi:
        out.append(f"fem.steps_per_period: got {fs.steps_per_period!r}; the FEM time step T_S/steps_per_period = "
                   f"{dt:.3g} s (T_S = {period:.4g} s from device.screw.omega_rpm) must lie in {lo} ... {hi} s")
    if not 1e-4 <= period <= 1e4:
        out.append(f"device.screw.omega_rpm: got {dev.screw.omega_rpm!r}; the screw period T_S = {period:.4g} s must "
                   f"lie in 1e-4 ... 1e4 s for the FEM")
    n_max = max(fs.n_periods, fs.max_periods or 0.0)
    if fs.max_periods is not None and n_max < PERIODIC_MIN_PERIODS:
        out.append(f"fem.max_periods: got {fs.max_periods!r}; the periodic criterion compares {PERIODIC_RUN} "
                   f"consecutive complete periods after the first, so it cannot be met in fewer than "
                   f"{PERIODIC_MIN_PERIODS} periods: allowed >= {PERIODIC_MIN_PERIODS} (or null: stop at "
                   f"fem.n_periods)")
    if fs.inlet_angle is not None and fs.inlet_angle * math.pi / 180 < _gap_angle_floor(scene):
        out.append(f"fem.inlet_angle: got {fs.inlet_angle!r}; the FEM domain needs at least 4 element rows "
                   f"between the inlet and the gap: allowed >= {math.degrees(_gap_angle_floor(scene)):.3g} deg on "
                   f"this mesh (fem.mesh.size = {fs.mesh.size})")
    if n_max * period > 1e5:
        key = "fem.max_periods" if fs.max_periods is not None and fs.max_periods > fs.n_periods else "fem.n_periods"
        out.append(f"{key}: got {n_max!r}; {n_max:g} screw periods of {period:.4g} s exceed the FEM's 1e5 s")
    if not 2 * fs.trace_offset < dev.rolls.width:
        out.append(f"fem.trace_offset: got {fs.trace_offset!r}; must be below half the roll width device.rolls.width/2 "
                   f"= {dev.rolls.width / 2:.4g} m")
    if not dev.rolls.gap_fem < dev.chamber.width:
        out.append(f"device.rolls.gap_fem: got {dev.rolls.gap_fem!r}; must be smaller than device.chamber.width = "
                   f"{dev.chamber.width!r}")
    if not dev.chamber.width / 2 < dev.rolls.gap_fem / 2 + dev.rolls.diameter / 2:
        out.append(f"device.chamber.width: got {dev.chamber.width!r}; the FEM's rolls (axes at gap_fem/2 + diameter/2 "
                   f"= {(dev.rolls.gap_fem + dev.rolls.diameter) / 2:.4g} m) must close the chamber: need width < "
                   f"device.rolls.gap_fem + device.rolls.diameter")
    return out


@dataclass(frozen=True)
class FEMSettings:
    """Everything the FEM stage needs (SI units); a field named like a key of the scene's fem section is that key."""
    geometry: NipGeometry = field(default_factory=NipGeometry)
    mesh: NipMeshParams = field(default_factory=NipMeshParams)
    flow: FlowSettings = field(default_factory=FlowSettings)
    period: float = SCENE_DEVICE.screw.period        # s, screw period T_S (for the phase of a periodic inlet)
    t_end: float = SCENE_FEM.n_periods * SCENE_DEVICE.screw.period   # s, simulated time (the least, with t_max)
    t_max: float | None = None           # s, march past t_end until the periodic state (storage criterion), up to this
    periodic_tolerance: float = SCENE_FEM.periodic_tolerance
    record_from: float = 0.0             # s, first recorded time
    n_x_out: int = 21                    # output grid across the width
    n_angle_out: int = 25                # output grid over the roll angle
    uniform_inlet_velocity: float | None = SCENE_FEM.uniform_inlet_velocity   # m/s (None: from ribbon_density_target)
    ribbon_density_target: float = SCENE_FEM.ribbon_density_target
    trace_offset: float = SCENE_FEM.trace_offset   # m, A and B from the seals
    fields_every: int = 6                # write the field files every n steps (0: only the last)
    alpha: float = SCENE_FEM.alpha       # DPC transition parameter α (eq. 3.4, 3.5)
    z_cg: float | None = None            # m, the CG plane the feed is given on (None: the inlet plane itself)
    periodic_map_tolerance: float = SCENE_FEM.periodic_map_tolerance
    notes: tuple = ()                    # adaptor notes (e.g. a raised regularisation), copied to metrics.json

    def __post_init__(self):
        for name, lo, hi in (("period", 1e-4, 1e4), ("t_end", 1e-6, 1e5), ("ribbon_density_target", 0.05, 0.99),
                             ("trace_offset", 0.0, 1.0), ("periodic_tolerance", 1e-9, 1.0),
                             ("periodic_map_tolerance", 1e-9, 1.0)):
            v = getattr(self, name)
            if not (np.isfinite(v) and lo <= v <= hi):
                raise FEMInputError(f"FEMSettings.{name} = {v!r}: allowed {lo} ... {hi}")
        if self.t_max is not None and not (np.isfinite(self.t_max) and self.t_end <= self.t_max <= 1e5):
            raise FEMInputError(f"FEMSettings.t_max = {self.t_max!r}: allowed t_end ({self.t_end}) ... 1e5 s")
        if self.z_cg is not None and not (np.isfinite(self.z_cg) and self.z_cg <= self.geometry.z_in + 1e-12):
            raise FEMInputError(f"FEMSettings.z_cg = {self.z_cg!r}: the CG plane must lie upstream of the inlet "
                                f"z_in = {self.geometry.z_in}")
        if not 2 * self.trace_offset < self.geometry.w_roll:
            raise FEMInputError(f"FEMSettings.trace_offset = {self.trace_offset} m must be below half the roll width "
                                f"{self.geometry.w_roll / 2} m")
        for name in ("n_x_out", "n_angle_out"):
            if int(getattr(self, name)) < 2:
                raise FEMInputError(f"FEMSettings.{name} = {getattr(self, name)!r}: at least 2")


def settings_from_scene(scene) -> FEMSettings:
    """Map a B050H scene onto FEMSettings (see docs/fem-flow.md for the keys and units); a value the settings refuse
    raises :class:`FEMInputError` naming its scene key."""
    dev = scene.device
    if getattr(dev, "kind", None) != "b050h":
        raise FEMInputError(f"device.kind: got {getattr(dev, 'kind', None)!r}; the FEM stage needs the 'b050h' device "
                            "(rolls)")
    problems = _scene_problems(scene)
    if problems:
        raise FEMInputError(*problems)
    try:
        return _settings_from_scene(scene)
    except ValueError as exc:   # a range of the settings records not mirrored in _scene_problems
        raise FEMInputError(_scene_message(str(exc))) from None


#: the FlowSettings fields that are keys of the scene's fem section, copied by name
_FLOW_KEYS = tuple(f.name for f in fields(FlowSettings) if f.name in type(SCENE_FEM).model_fields)


def _settings_from_scene(scene) -> FEMSettings:
    dev = scene.device
    r, pl, fs = dev.rolls, dev.planes, scene.fem
    geo = NipGeometry(d_roll=r.diameter, w_roll=r.width, gap=r.gap_fem, w_chamber=dev.chamber.width,
                      z_in=inlet_plane(scene), z_gap=pl.z4)
    h = fs.mesh.size
    h_gap = fs.mesh.size * fs.mesh.refinement
    mp = NipMeshParams(n_z=max(4, math.ceil((geo.z_gap - geo.z_in) / h)), n_y=max(2, math.ceil(geo.gap / h_gap)),
                       n_x=max(2, math.ceil(geo.w_roll / h)), cell=fs.mesh.cell)
    period = dev.screw.period
    eff = scene.effects.fem
    rate_ref = r.omega * r.diameter / 2 / r.gap_fem
    eps0 = min(max(fs.strain_rate_reg, RATE0_REL_MIN * rate_ref), rate_ref)
    notes = ()
    if eps0 != fs.strain_rate_reg:
        notes = (f"fem.strain_rate_reg = {fs.strain_rate_reg} 1/s raised to {eps0:.4g} 1/s "
                 f"({eps0 / rate_ref:.3g} x the process rate {rate_ref:.4g} 1/s): the staggered Newton scheme is only "
                 f"measured to converge down to {RATE0_REL_MIN} x the process rate",)
    flow = FlowSettings(**{k: getattr(fs, k) for k in _FLOW_KEYS} | dict(
        omega_roll=r.omega, dt=period / fs.steps_per_period, strain_rate_reg=eps0,
        roll_friction=fs.roll_friction if eff.roll_friction == "coulomb" else 0.0,
        seal_friction=fs.seal_friction if eff.seal_friction == "coulomb" else 0.0))
    t_max = None if fs.max_periods is None else max(fs.max_periods, fs.n_periods) * period
    return FEMSettings(geometry=geo, mesh=mp, flow=flow, period=period, t_end=fs.n_periods * period, t_max=t_max,
                       periodic_tolerance=fs.periodic_tolerance, uniform_inlet_velocity=fs.uniform_inlet_velocity,
                       trace_offset=fs.trace_offset, alpha=fs.alpha, ribbon_density_target=fs.ribbon_density_target,
                       z_cg=pl.z1, periodic_map_tolerance=fs.periodic_map_tolerance, notes=notes)


def inlet_plane(scene) -> float:
    """z of the FEM inlet plane [m]: the roll angle ``fem.inlet_angle`` θ_in, z_in = z4 − R sin θ_in, or the CG
    plane z1 where that lies downstream of it (or where the key is null: the thesis' domain)."""
    dev, fs = scene.device, scene.fem
    z1 = dev.planes.z1
    if fs.inlet_angle is None:
        return z1
    R = dev.rolls.diameter / 2
    return max(z1, dev.planes.z4 - R * math.sin(math.radians(fs.inlet_angle)))


def preflight(scene) -> FEMSettings:
    """Raise :class:`FEMInputError` (scene keys) if the stage would refuse ``scene`` before reading its inlet;
    returns the settings.

    Checks the settings (:func:`settings_from_scene`) and, for ``effects.fem.inlet: uniform``, the overfeed
    estimate of ``NipFlow.check_feed``: the inlet feed must leave through the gap below the density ceiling,
    ρ_in U A_in < ρ_ceiling δ_min w_R ω_R R (A_in: the inlet section at z1). A CG inlet's feed is checked by the
    run, from the CG output.
    """
    st = settings_from_scene(scene)
    if scene.effects.fem.inlet == "uniform":
        g, fl = st.geometry, st.flow
        U = st.uniform_inlet_velocity or _default_speed(st)
        a_in = float(g.area(feed_plane(st)))
        v_roll = fl.omega_roll * g.radius
        rho_gap = fl.inlet_density * U * a_in / (g.gap * g.w_roll * v_roll)
        if rho_gap >= fl.density_ceiling:
            if st.uniform_inlet_velocity:
                raise FEMInputError(
                    f"fem.uniform_inlet_velocity: got {st.uniform_inlet_velocity!r} m/s; the feed at fem.inlet_density = "
                    f"{fl.inlet_density} through the inlet section {a_in:.4g} m^2 needs a ribbon density of {rho_gap:.3f} at "
                    f"the roll surface speed {v_roll:.4g} m/s through device.rolls.gap_fem = {g.gap} m x "
                    f"device.rolls.width = {g.w_roll} m, not below fem.density_ceiling = {fl.density_ceiling}: need "
                    f"fem.uniform_inlet_velocity < {U * fl.density_ceiling / rho_gap:.4g} m/s (or faster or wider rolls)")
            raise FEMInputError(
                f"fem.ribbon_density_target: got {st.ribbon_density_target!r}; the default uniform inlet speed aims at "
                f"this ribbon density, which must be below fem.density_ceiling = {fl.density_ceiling}")
    return st


def uniform_inlet(speed: float):
    """Inlet callable u = (0, 0, speed)."""
    def f(points, t):
        p = np.asarray(points, float)
        out = np.zeros((len(p), 3))
        out[:, 2] = speed
        return out
    return f


def periodic_inlet(speed: float, amplitude: float, period: float, width: float):
    """Analytic screw-like inlet: u_z = speed (1 + amplitude sin(2π t/T_S − π x/w)), a lateral wave over the width
    travelling with the screw period (amplitude < 1)."""
    def f(points, t):
        p = np.asarray(points, float)
        out = np.zeros((len(p), 3))
        out[:, 2] = speed * (1.0 + amplitude * np.sin(2 * np.pi * t / period - np.pi * p[:, 0] / width))
        return out
    return f


def feed_plane(st: FEMSettings) -> float:
    """z of the plane the feed is given on [m]: the CG plane, or the inlet plane where none is set."""
    return st.geometry.z_in if st.z_cg is None else st.z_cg


def _default_speed(st: FEMSettings) -> float:
    """The uniform feed's speed on the feed plane for the target ribbon density (mass balance)."""
    g = st.geometry
    a_in = float(g.area(feed_plane(st)))
    v_roll = st.flow.omega_roll * g.radius
    return st.ribbon_density_target * g.gap * g.w_roll * v_roll / (st.flow.inlet_density * a_in)


def feed_inlet(st: FEMSettings, inlet):
    """The inlet callable the FEM uses: ``inlet`` (given on the feed plane) carried to the FEM inlet plane
    (fem/flow/feed_transport.py); returns (callable, transport record or None)."""
    if st.z_cg is None or st.geometry.z_in - st.z_cg < 1e-12:
        return inlet, None
    from fem.flow.feed_transport import carried_inlet
    return carried_inlet(inlet, st.geometry, st.z_cg, st.period)


def _cg_inlet(path, replicate: int | None = None):
    from coarse_grain.keys import InletInterpolator
    from pipeline.contracts.inlet_fields import read_inlet_fields
    interp = InletInterpolator(read_inlet_fields(path), outside="clamp", replicate=replicate)

    def f(points, t):
        p = np.asarray(points, float)
        return interp.velocity(p[:, :2], t)
    return f, interp.period


def fingerprint(st: FEMSettings, inlet_id: str) -> str:
    """SHA-256 of everything that changes the solution up to a time t (the settings but the end times and the output
    cadence, and the inlet's identity): a checkpoint with this fingerprint continues this run."""
    import hashlib
    d = asdict(replace(st, t_end=1.0, t_max=None, fields_every=0, notes=()))
    text = json.dumps({"settings": d, "inlet": inlet_id}, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()


def run_settings(st: FEMSettings, inlet, outdir=None, scene_text: str = "", comm=None,
                 extra_metrics: dict | None = None, inlet_id: str = "", progress=None) -> dict:
    """Build the mesh, march to t_end (or on to the periodic state, up to t_max), write outputs to ``outdir`` (if
    given) and return the metrics.

    With ``outdir`` and an ``inlet_id`` (a string naming the inlet: a hash of the inlet file, or the uniform speed),
    the state is checkpointed to ``outdir/checkpoint.npz`` at every screw period, and a run whose checkpoint fits
    (same fingerprint, not past the end) resumes from it: raising ``t_end``/``t_max`` continues a finished run."""
    import time
    wall0 = time.perf_counter()    # the stage's wall time: mesh, forms, march and outputs (the march alone is below)

    import dolfinx_solver  # noqa: F401
    from mpi4py import MPI

    from fem.dpc import load_table
    from fem.flow import NipFlow
    from fem.flow.march import march
    from fem.flow.outputs import NipProbe
    from meshes.nip_mesh import build_nip_mesh

    comm = comm or MPI.COMM_WORLD
    inlet, transport = feed_inlet(st, inlet)
    mesh, ft = build_nip_mesh(st.geometry, st.mesh, comm)
    flow = NipFlow(mesh, ft, st.geometry, st.flow, load_table(st.alpha), inlet)
    feed = flow.check_feed(np.linspace(0.0, st.period, 8, endpoint=False))
    probe = NipProbe(flow, nx=st.n_x_out, na=st.n_angle_out, ab_offset=st.trace_offset)
    writers = _open_writers(flow, outdir) if outdir is not None else None
    k = [0]
    feed_zone = FeedZoneMonitor(flow)

    def cb(fl):
        k[0] += 1
        feed_zone.sample()
        if writers and st.fields_every and k[0] % st.fields_every == 0:
            for w in writers:
                w.write(fl.t)

    from fem.flow import checkpoint as ckpt
    ck_path = Path(outdir) / "checkpoint.npz" if (outdir is not None and inlet_id) else None
    fp = fingerprint(st, inlet_id) if ck_path is not None else ""
    t_stop = st.t_max if st.t_max is not None else st.t_end
    series, resumed, notes = None, None, []
    if ck_path is not None and ck_path.exists():
        ck = ckpt.read_checkpoint(ck_path)
        t_ck = float(ck["meta"]["t"])
        if not ckpt.matches(ck, fp):
            notes.append(f"checkpoint {ck_path.name} is of another problem (settings or inlet differ): not used, "
                         f"overwritten")
        elif t_ck > t_stop * (1 + 1e-9):
            notes.append(f"checkpoint {ck_path.name} is at t = {t_ck:.6g} s, past this run's end {t_stop:.6g} s: "
                         f"not used, overwritten")
        else:
            ckpt.restore(flow, ck)
            series, resumed = ck["series"], t_ck
            k[0] = len(series.get("times", []))
    state = {"periodic": None}

    def periodic(rec, t) -> bool:
        """The march-on criterion: past t_end, the last PERIODIC_RUN complete periods each stored less than
        periodic_tolerance of their inflow and changed the ribbon map by less than periodic_map_tolerance."""
        b = period_checks(rec, st)
        last = b[-1] if b else None
        return st.t_max is not None and t >= st.t_end * (1 - 1e-9) and _settled_run(b, st), last

    if resumed is not None and periodic(series, resumed)[0]:      # a finished march to the periodic state: done
        t_stop, state["periodic"] = resumed, resumed
    bar = _Progress(st, t_stop, flow.t, progress if flow.comm.rank == 0 else "off")   # one display, not one per rank

    def on_period(fl, rec):
        if ck_path is not None:
            ckpt.write_checkpoint(ck_path, fl, rec, {"fingerprint": fp, "steps": k[0]})
        ok, last = periodic(rec, fl.t)
        bar.end_of_period(fl.t, last)
        if ok:
            state["periodic"] = float(fl.t)
        return ok

    try:
        res = march(flow, probe, t_stop, st.record_from, callback=cb, series=series, period=st.period,
                    on_period=on_period)
        bar.close(done=True)
    finally:
        bar.close()
    if ck_path is not None and (resumed is None or flow.t > resumed):   # the end state too: a later run continues it
        ckpt.write_checkpoint(ck_path, flow, res, {"fingerprint": fp, "steps": k[0]})
    if resumed is not None:
        res["messages"].insert(0, f"resumed from the checkpoint at t = {resumed:.6g} s")
    res["messages"] = notes + res["messages"]
    res["periodic_reached_at"] = state["periodic"]
    if writers:
        for w in writers:
            w.write(flow.t)
            w.close()
    metrics = _metrics(st, flow, res, feed)
    if not feed_zone.stress:      # a resumed run that was finished: the checkpoint's state stands for the period
        feed_zone.sample()
    metrics["inlet_plane"] = inlet_plane_record(st, transport)
    metrics["feed_needs"] = feed_needs(st, feed)
    metrics.update(plug_checks(st, flow, res, feed_zone, metrics))
    metrics["resumed_from_t_s"] = resumed
    metrics["checkpoint"] = ck_path.name if ck_path is not None else None
    metrics.update(extra_metrics or {})
    metrics["wall_time_s"] = time.perf_counter() - wall0
    if outdir is not None:
        _write_outputs(st, probe, res, metrics, Path(outdir), scene_text, comm)
    res["probe_x"] = probe.x
    res["roll_angle"] = probe.roll_angle
    metrics["_series"] = res
    return metrics


class FeedZoneMonitor:
    """Per step: the mean inlet normal stress −n·σ·n over the inlet [Pa], and the mean and largest relative
    density of the feed zone (the chamber up to where the rolls begin, or, with the inlet on the rolls, the first
    20 % of the domain's length)."""

    def __init__(self, flow):
        import dolfinx
        import ufl
        self.flow = flow
        g = flow.geo
        self.z_end = g.z_meet if g.z_meet > g.z_in + 1e-12 else g.z_in + 0.2 * (g.z_gap - g.z_in)
        n_own = flow.Q.dofmap.index_map.size_local
        z = flow.Q.tabulate_dof_coordinates()[:n_own, 2]
        self.sel = np.flatnonzero(z <= self.z_end + 1e-12)
        self.w = flow._m_lump[self.sel]
        n = ufl.FacetNormal(flow.mesh)
        self.form = dolfinx.fem.form(-ufl.dot(n, ufl.dot(flow.sigma(flow.u), n)) * flow.ds(flow.tags["inlet"]))
        self.stress, self.rho_mean, self.rho_max = [], [], []

    def sample(self):
        from mpi4py import MPI
        fl = self.flow
        self.stress.append(fl._assemble(self.form) / fl.A_inlet)
        r = fl.rho.x.array[self.sel]
        num = fl.comm.allreduce(float(np.dot(self.w, r)))
        den = fl.comm.allreduce(float(np.sum(self.w)))
        self.rho_mean.append(num / den if den > 0 else float("nan"))
        self.rho_max.append(fl.comm.allreduce(float(np.max(r)) if len(r) else -np.inf, op=MPI.MAX))


def plug_checks(st: FEMSettings, flow, res, zone: FeedZoneMonitor, m: dict) -> dict:
    """The no-plug checks of the last period: feed-zone density against ρ_in, the mean inlet normal stress, the
    domain's mass against the no-slip and Johanson estimates (fem/nip_estimates.py), and the peak pressure against
    the die-curve pressure at the ribbon density (fem-material.md)."""
    from fem.material.die import die_compaction_curve
    from fem.nip_estimates import domain_mass_estimates
    n_last = max(1, int(round(st.period / st.flow.dt)))
    rho_in = st.flow.inlet_density

    def last_mean(a):
        a = np.asarray(a[-n_last:], float)
        return float(np.mean(a)) if len(a) else None

    zmean, zmax = last_mean(zone.rho_mean), (float(np.max(zone.rho_max[-n_last:])) if zone.rho_max else None)
    out = {"feed_zone": {"z_from_m": float(st.geometry.z_in), "z_to_m": float(zone.z_end),
                         "rho_mean_last_period": zmean, "rho_max_last_period": zmax, "rho_in": rho_in,
                         "mean_within_0_05_of_rho_in": (zmean is not None and zmean - rho_in <= 0.05)},
           "inlet_normal_stress_Pa": last_mean(zone.stress)}
    alpha = None
    try:
        from fem.johanson import johanson_inputs_from_dpc, nip_angle
        rho_gap = m["ribbon_density_estimate"]
        inp = johanson_inputs_from_dpc(rho_in, max(rho_gap, 1.01 * rho_in), st.flow.roll_friction)
        alpha = nip_angle(inp["K"], inp["delta"], inp["phi_w"], st.geometry.d_roll, st.geometry.gap)
    except Exception as exc:  # Johanson's theory has no nip angle for every input: report, do not fail the run
        out["johanson_note"] = f"no Johanson estimate: {exc}"
    est = domain_mass_estimates(st.geometry, m["ribbon_density_estimate"], rho_in, alpha)
    est["fem"] = last_mean(res["mass_total"])
    for k in ("no_slip", "johanson", "cold_start"):
        if est.get(k):
            est[f"fem_over_{k}"] = est["fem"] / est[k] if est["fem"] is not None else None
    out["domain_mass"] = est
    p_die = float(die_compaction_curve(m["ribbon_density_mean"]).axial_stress)
    out["die_curve"] = {"rho_gap": m["ribbon_density_mean"], "die_pressure_at_rho_gap_Pa": p_die,
                        "peak_over_die": m["peak_pressure_Pa"] / p_die if p_die > 0 else None}
    return out


def feed_needs(st: FEMSettings, feed: dict) -> dict:
    """What the press needs to make the target ribbon density of this feed (mass balance, ρ_in Q = ρ_t δ w_R ω_R R):
    the gap at the scene's roll speed, or the roll speed at the scene's gap."""
    g, fl = st.geometry, st.flow
    q = fl.inlet_density * feed["inlet_volume_rate"]
    rho_t = st.ribbon_density_target
    return {"inlet_density": fl.inlet_density, "ribbon_density_target": rho_t,
            "gap_for_target_m": q / (rho_t * g.w_roll * fl.omega_roll * g.radius),
            "roll_rpm_for_target": q / (rho_t * g.gap * g.w_roll * g.radius) * 60 / (2 * math.pi)}


def inlet_plane_record(st: FEMSettings, transport) -> dict:
    """Where the FEM inlet lies and how the feed reaches it (metrics.json ``inlet_plane``)."""
    g = st.geometry
    s = min((g.z_gap - g.z_in) / g.radius, 1.0)
    rec = {"z_in_m": float(g.z_in), "roll_angle_deg": float(np.degrees(np.arcsin(s))),
           "on_rolls": bool(g.z_in >= g.z_meet - 1e-12), "carried_from_cg_plane": transport is not None}
    if transport is not None:
        rec.update(transport.as_dict())
        rec["transit_periods"] = transport.transit_s / st.period
    return rec


def _open_writers(flow, outdir):
    from fem.flow.field_files import FieldFiles   # velocity.bp (VTX); density and pressure in fields.xdmf
    return [FieldFiles(flow, outdir)]


def periodic_stats(t, y, period):
    """Mean, amplitude and phase of a least-squares sinusoid with the given period (for metrics)."""
    if len(t) < 4:
        return {"mean": float(np.mean(y)) if len(y) else float("nan"), "amplitude": 0.0}
    A = np.column_stack([np.ones_like(t), np.sin(2 * np.pi * t / period), np.cos(2 * np.pi * t / period)])
    c, *_ = np.linalg.lstsq(A, y, rcond=None)
    return {"mean": float(c[0]), "amplitude": float(np.hypot(c[1], c[2])),
            "phase_rad": float(np.arctan2(c[2], c[1]))}


def _metrics(st, flow, res, feed) -> dict:
    t = res["times"]
    last = slice(max(0, len(t) - max(1, int(round(st.period / st.flow.dt)))), None)   # last period
    # the length of each step of the last period: a run whose end is not a whole number of steps from its start
    # ends on a shorter step (march.py), so the period means are weighted by the step (the mass budget below
    # closes only then: with equal weights a last step of 0.6 dt left 0.14 % of the inflow unaccounted)
    i0 = last.start - 1 if last.start > 0 else last.start
    w = np.diff(np.r_[t[i0] if last.start > 0 else t[0] - st.flow.dt, t[last]]) if len(t) else np.zeros(0)

    def mean(a):
        """The step-weighted mean over the last period (along the first axis)."""
        return np.tensordot(w, np.asarray(a)[last], axes=(0, 0)) / np.sum(w)

    m = {
        "n_cells": int(flow.mesh.topology.index_map(3).size_global),
        "n_velocity_dofs": int(flow.V.dofmap.index_map.size_global * 3),
        "mpi_ranks": int(flow.comm.size),
        "t_end_s": float(flow.t), "dt_s": float(st.flow.dt), "period_s": float(st.period),
        "inlet_volume_rate_m3_s": feed["inlet_volume_rate"],
        "ribbon_density_estimate": feed["ribbon_density_estimate"],
        "inlet_nodal_flux_ratio": feed["inlet_nodal_flux_ratio"],
        "mass_in_last_period": float(mean(res["mass_in"])),
        "mass_out_last_period": float(mean(res["mass_out"])),
        "peak_pressure_Pa": float(mean(res["peak_pressure"])),
        "nip_angle_deg": float(np.degrees(mean(res["nip_angle"]))),
        "neutral_angle_deg": float(np.degrees(mean(res["neutral_angle"]))),
        "roll_force_upper_N": [float(v) for v in mean(res["force_upper"])],
        "roll_force_lower_N": [float(v) for v in mean(res["force_lower"])],
        "roll_torque_upper_Nm": float(mean(res["torque_upper"])),
        "roll_torque_lower_Nm": float(mean(res["torque_lower"])),
        "ribbon_density_mean": float(np.mean(mean(res["density_gap"]))),   # over time, then x
        "newton_iterations_total": int(np.sum(res["newton_its"])),
        "step_cuts": int(np.sum(res["cuts"])),
        "density_clipped_low": int(np.sum(res["clipped_low"])),
        "density_clipped_high": int(np.sum(res["clipped_high"])),
        "solver_messages": list(st.notes) + list(res["messages"]),
        "rate0_1_s": float(flow.rate0_target), "velocity_degree": int(st.flow.velocity_degree),
        "outlet": st.flow.outlet,
        "wall_time_march_s": float(res["wall_time"]),
    }
    mi, mo = m["mass_in_last_period"], m["mass_out_last_period"]
    m["mass_balance_rel_error"] = float(abs(mi - mo) / mi) if mi else float("nan")
    # the budget of the last period: in − out = storage rate d/dt∫ρ + mass removed by the density clip
    tl, Ml = t[last], res["mass_total"][last]
    # from the state before the window's first step (the end of the previous period), so that storage covers the
    # same steps as the mean in- and outflow (in − out = storage + clipped); from the window's first step it missed
    # one step (2.4 % against the period budget's −0.2 % on the periodic tiny nip)
    span = float(tl[-1] - t[i0]) if len(tl) > 1 else 0.0
    m["mass_storage_rate_last_period"] = (float((Ml[-1] - res["mass_total"][i0]) / span) if span > 0
                                          else float("nan"))
    dt_rec = float(np.sum(w))
    m["mass_clipped_rate_last_period"] = float(np.sum(res["clipped_mass"][last]) / dt_rec) if dt_rec > 0 else 0.0
    moved = res.get("moved_mass")
    m["mass_moved_rate_last_period"] = (float(np.sum(moved[last]) / dt_rec)
                                        if moved is not None and len(moved) == len(t) and dt_rec > 0 else 0.0)
    m["density_ceiling"], m["ceiling_mode"] = float(st.flow.density_ceiling), st.flow.ceiling_mode
    if mi and m["mass_moved_rate_last_period"] > 0.01 * mi:
        moved_frac = m["mass_moved_rate_last_period"] / mi
        m["solver_messages"].append(
            f"the mass-conserving density ceiling {st.flow.density_ceiling} moved {moved_frac:.1%} "
            f"of the inflow in the last period to neighbouring nodes (fem/flow/ceiling.py): the powder is pressed "
            f"against the ceiling (a compaction front or a jam); the mass is kept, its placement is the limiter's")
    if mi and abs(m["mass_clipped_rate_last_period"]) > 0.01 * mi:
        m["solver_messages"].append(
            f"the density clip to [{st.flow.density_floor}, {st.flow.density_ceiling}] removed "
            f"{m['mass_clipped_rate_last_period'] / mi:.1%} of the inflow in the last period (net, relative density "
            f"x m^3/s): the powder jams at the ceiling and the outlet mass rate is not the inlet rate; refine the "
            f"mesh (above all across the gap) or lower the feed")
    storage = m["mass_storage_rate_last_period"]
    if mi and np.isfinite(storage) and abs(storage) > st.periodic_tolerance * mi:
        m["solver_messages"].append(
            f"the stored mass still changes by {storage / mi:.1%} of the inflow per unit "
            f"time in the last period: the transient is not over " + (
                "(raise fem.n_periods, or set fem.max_periods to march on to the periodic state; a run resumes from "
                "its checkpoint)" if st.t_max is None else "(see the periodic state below)"))
    for k in ("pressure_A", "pressure_B", "density_A", "density_B"):
        m[k] = periodic_stats(t[last], res[k][last], st.period)
    budget = period_checks(res, st)
    for b in budget:    # the ribbon density and the peak of each period, next to its mass budget
        sel = (t > b["t_start_s"] + 1e-9 * st.period) & (t <= b["t_end_s"] + 1e-9 * st.period)
        b["ribbon_density_mean"] = float(np.mean(res["density_gap"][sel]))
        b["peak_pressure_Pa"] = float(np.mean(res["peak_pressure"][sel]))
    m["period_budget"] = budget
    reached = res.get("periodic_reached_at")
    ok = reached is not None or _settled_run(budget, st)
    m["periodic_state"] = {
        "criterion": (f"{PERIODIC_RUN} consecutive screw periods each with |stored mass| < {st.periodic_tolerance:g} x "
                      f"their inflow and a ribbon-map change < {st.periodic_map_tolerance:g} from the period before"),
        "requested": st.t_max is not None,
        "reached": ok,
        "t_reached_s": reached if reached is not None else (float(flow.t) if ok else None),
        "periods_to_reach": (reached if reached is not None else float(flow.t)) / st.period if ok else None,
        "t_max_s": st.t_max, "periods_marched": float(flow.t / st.period),
        "cpu_time_march_s": (float(res["cpu_s"][-1]) if len(res.get("cpu_s", [])) else float("nan"))}
    if st.t_max is not None and not m["periodic_state"]["reached"]:
        m["solver_messages"].append(
            f"the periodic state was not reached by t_max = {st.t_max:.6g} s ({st.t_max / st.period:g} periods): "
            f"raise fem.max_periods (the run resumes from its checkpoint)")
    return m


def _settled(last: dict | None, tol: float) -> bool:
    """One period's storage test: its stored mass changed by less than tol × its inflow."""
    return last is not None and last["storage_over_inflow"] is not None and abs(last["storage_over_inflow"]) < tol


def _settled_run(budget: list[dict], st: FEMSettings) -> bool:
    """The periodic-state criterion: each of the last PERIODIC_RUN periods passes the storage test and changed the
    ribbon map by less than ``st.periodic_map_tolerance`` from the period before (one lucky period does not stop a
    march)."""
    run = budget[-PERIODIC_RUN:]
    return len(run) == PERIODIC_RUN and all(
        _settled(b, st.periodic_tolerance) and b.get("ribbon_map_change") is not None
        and b["ribbon_map_change"] < st.periodic_map_tolerance for b in run)


def map_changes(times, maps, period: float) -> dict[int, float]:
    """Relative L2 change ‖D_k − D_{k−1}‖ / ‖D_k‖ of a map D (steps × x) over the steps of period k against those
    of period k − 1, for each complete period k whose predecessor has as many steps (period numbers from 1)."""
    t = np.asarray(times, float)
    D = np.asarray(maps, float)
    if len(t) < 2:
        return {}
    out, prev = {}, None
    for k in range(int(np.floor(t[-1] / period + 1e-9))):
        a, b = k * period, (k + 1) * period
        sel = (t > a + 1e-9 * period) & (t <= b + 1e-9 * period)
        cur = D[sel]
        if prev is not None and len(prev) == len(cur) and len(cur):
            norm = float(np.linalg.norm(cur))
            out[k + 1] = float(np.linalg.norm(cur - prev) / norm) if norm > 0 else float("inf")
        prev = cur
    return out


def period_checks(rec, st: FEMSettings) -> list[dict]:
    """The mass budget of every complete period (:func:`period_budget`) with its ribbon-map change."""
    b = period_budget(rec["times"], rec["mass_in"], rec["mass_out"], rec["mass_total"], rec["clipped_mass"],
                      st.period, rec.get("moved_mass"))
    ch = map_changes(rec["times"], rec["density_gap"], st.period) if len(rec.get("density_gap", [])) else {}
    for p in b:
        p["ribbon_map_change"] = ch.get(p["period"])
    return b


def period_budget(times, mass_in, mass_out, mass_total, clipped, period: float, moved=None) -> list[dict]:
    """Mass budget of every complete screw period k (kT, (k+1)T] covered by the record (rates in relative
    density × m³/s): inflow ∫ṁ_in dt and outflow ∫ṁ_out dt by the rectangle rule on the recorded steps,
    storage = ∫ρ dx at the period's end − at its start (None for a period whose start is not recorded), clipped
    mass Σ of the density clip; each divided by the inflow.  With ``moved`` (per step, as long as ``times``) also
    the mass the conserving ceiling moved (kept, so not a term of the budget) over the inflow."""
    t = np.asarray(times, float)
    if len(t) < 2:
        return []
    q_in, q_out, M, clip = (np.asarray(a, float) for a in (mass_in, mass_out, mass_total, clipped))
    mv = np.asarray(moved, float) if moved is not None and len(moved) == len(t) else None
    dt = np.diff(np.r_[t[0] - (t[1] - t[0]), t])
    out = []
    for k in range(int(np.floor(t[-1] / period + 1e-9))):
        a, b = k * period, (k + 1) * period
        sel = np.where((t > a + 1e-9 * period) & (t <= b + 1e-9 * period))[0]
        if len(sel) < 2:
            continue
        before = np.where(t <= a + 1e-9 * period)[0]
        inflow = float(np.sum(q_in[sel] * dt[sel]))
        if inflow <= 0:
            continue
        storage = float(M[sel[-1]] - M[before[-1]]) if len(before) else None
        out.append({"period": k + 1, "t_start_s": a, "t_end_s": b,
                    "outflow_over_inflow": float(np.sum(q_out[sel] * dt[sel])) / inflow,
                    "storage_over_inflow": storage / inflow if storage is not None else None,
                    "clipped_over_inflow": float(np.sum(clip[sel])) / inflow})
        if mv is not None:
            out[-1]["moved_over_inflow"] = float(np.sum(mv[sel])) / inflow
    return out


class _Progress:
    """Progress of the FEM march on the stages' one display (``pipeline.progress.StageProgress``): a bar over
    simulated time on a terminal, a line per screw period with ``ROLLCOMP_PROGRESS=log`` (the Snakemake rules)."""

    def __init__(self, st, t_end, t0, flag=None):
        from pipeline.progress import StageProgress
        self.period = st.period
        self.display = StageProgress(t_end, t0=t0, stage="FEM", flag=flag, every=0.0)

    def end_of_period(self, t, last):
        stored = "first period" if last is None or last["storage_over_inflow"] is None else \
            f"stored {last['storage_over_inflow']:+.1%} of the inflow, clipped {last['clipped_over_inflow']:.1%}" + (
                f", moved by the ceiling {last['moved_over_inflow']:.1%}" if last.get("moved_over_inflow") else "") + (
                f", ribbon map changed {last['ribbon_map_change']:.2%}" if last.get("ribbon_map_change") is not None
                else "")
        self.display.update(t, f"period {t / self.period:.0f}", stored)

    def close(self, done=False):
        self.display.close(done=done)


def _write_outputs(st, probe, res, metrics, outdir, scene_text, comm):
    if comm.rank != 0:
        return
    from pipeline.contracts.nip import NipData, write_nip  # lazy: ground floor
    outdir.mkdir(parents=True, exist_ok=True)
    extra = {"nip_angle": res["nip_angle"], "neutral_angle": res["neutral_angle"],
             "force_upper": res["force_upper"], "force_lower": res["force_lower"],
             "torque_upper": res["torque_upper"], "torque_lower": res["torque_lower"],
             "mass_in": res["mass_in"], "mass_out": res["mass_out"], "velocity_z_mid": res["velocity_z_mid"],
             "density_mid": res["density_mid"], "inlet_velocity_z": res["inlet_velocity_z"],
             "inlet_y": np.tile(probe.y_inlet, (len(res["times"]), 1))}
    units = {"nip_angle": "rad", "neutral_angle": "rad", "force_upper": "N", "force_lower": "N",
             "torque_upper": "N m", "torque_lower": "N m", "mass_in": "m^3/s (relative density x volume rate)",
             "mass_out": "m^3/s (relative density x volume rate)",
             "velocity_z_mid": "m/s (t, roll angle, x) on y = 0", "density_mid": "- (t, roll angle, x) on y = 0",
             "inlet_velocity_z": "m/s (t, y, x) on the inlet plane", "inlet_y": "m (inlet sample y, repeated per t)"}
    data = NipData(x=probe.x, roll_angle=probe.roll_angle, times=res["times"], pressure_upper=res["pressure_upper"],
                   pressure_lower=res["pressure_lower"], density_gap=res["density_gap"], x_A=probe.x_A,
                   x_B=probe.x_B, pressure_A=res["pressure_A"], pressure_B=res["pressure_B"],
                   density_A=res["density_A"], density_B=res["density_B"], extra=extra)
    write_nip(outdir / "nip.h5", data, scene_text=scene_text, units=units)
    tmp = outdir / f".metrics.json.tmp-{os.getpid()}"
    tmp.write_text(json.dumps(metrics, indent=2, default=float) + "\n")
    os.replace(tmp, outdir / "metrics.json")


def run(scene, outdir, inlet=None, **overrides) -> dict:
    """Run the FEM stage for a scene; ``inlet``: path of inlet_fields.h5 or None (uniform inlet)."""
    st = preflight(scene)
    if overrides:
        st = replace(st, **overrides)
    dem_rate = None
    if inlet is not None:
        import hashlib
        f, period = _cg_inlet(inlet)
        st = replace(st, period=period)
        dem_rate = _dem_inlet_rate(inlet, st, float(scene.particles.density))
        if scene.fem.inlet_density_source == "cg":       # the DEM's mass rate, at its flux-weighted solid fraction
            phi = dem_rate["dem_inlet_solid_fraction_flux_weighted"]
            if not (np.isfinite(phi) and st.flow.density_floor < phi < st.flow.density_ceiling):
                raise FEMInputError(f"fem.inlet_density_source: got 'cg'; the CG field's flux-weighted solid "
                                    f"fraction at z1 is {phi!r}, outside the FEM's ({st.flow.density_floor}, "
                                    f"{st.flow.density_ceiling}): use 'scene' (fem.inlet_density)")
            st = replace(st, flow=replace(st.flow, inlet_density=float(phi)))
            dem_rate["fem_over_dem_inlet_mass_rate"] = 1.0
            dem_rate["fem_inlet_mass_rate_nominal"] = dem_rate["dem_inlet_mass_rate"]
        inlet_id = "cg:" + hashlib.sha256(Path(inlet).read_bytes()).hexdigest()
    else:
        U = st.uniform_inlet_velocity or _default_speed(st)
        f = uniform_inlet(U)
        inlet_id = f"uniform:{U!r}"
    text = ""
    try:
        import yaml
        text = yaml.safe_dump(scene.model_dump(mode="json"), sort_keys=False)
    except Exception:  # provenance text is best effort
        text = ""
    m = run_settings(st, f, outdir, scene_text=text, extra_metrics=dem_rate, inlet_id=inlet_id)
    series = m.pop("_series", None)
    if scene.fem.noise_band and inlet is not None and outdir is not None:
        m["noise_band"] = noise_band(st, inlet, series)
        m["wall_time_s"] += m["noise_band"]["wall_time_s"]
    if series is not None:
        m["side_to_side"] = side_to_side_record(st, series, m.get("noise_band"))
    if outdir is not None:
        tmp = Path(outdir) / f".metrics.json.tmp-{os.getpid()}"
        tmp.write_text(json.dumps(m, indent=2, default=float) + "\n")
        os.replace(tmp, Path(outdir) / "metrics.json")
    return m


def side_to_side_record(st: FEMSettings, series: dict, band: dict | None) -> dict:
    """metrics.json ``side_to_side`` (fem/side_to_side.py): over the last screw period, the first harmonic of the
    ribbon density and roll pressure at A and B and of A − B, resolved against the noise band's replicates, and
    the lag of the ribbon's side-to-side difference behind the inlet's."""
    from fem.side_to_side import first_harmonic, lag, side_to_side
    t = np.asarray(series["times"], float)
    n = max(1, int(round(st.period / st.flow.dt)))
    last = slice(max(0, len(t) - n), None)
    tl = t[last]
    rep = (lambda k: band.get(f"{k}_replicates")) if band else (lambda k: None)
    out = {"times_s": [float(tl[0]), float(tl[-1])], "period_s": st.period}
    for q in ("density", "pressure"):
        a, b = (np.asarray(series[f"{q}_{s}"], float)[last] for s in ("A", "B"))
        zero = np.zeros_like(a)
        z_rep = None if rep(f"{q}_A") is None else [zero] * len(rep(f"{q}_A"))
        out[q] = side_to_side(tl, a, b, st.period, rep(f"{q}_A"), rep(f"{q}_B"))
        out[f"{q}_A"] = side_to_side(tl, a, zero, st.period, rep(f"{q}_A"), z_rep)
        out[f"{q}_B"] = side_to_side(tl, b, zero, st.period, rep(f"{q}_B"), z_rep)
    vz = series.get("inlet_velocity_z")
    if vz is not None and len(vz) == len(t):
        vz = np.asarray(vz, float)[last]                      # (t, y, x) on the inlet plane
        nx = vz.shape[2]
        xs = np.linspace(-0.5, 0.5, nx) * st.geometry.w_roll
        iA = int(np.argmin(np.abs(xs - (-0.5 * st.geometry.w_roll + st.trace_offset))))
        iB = int(np.argmin(np.abs(xs - (0.5 * st.geometry.w_roll - st.trace_offset))))
        d_in = np.nanmean(vz[:, :, iA], axis=1) - np.nanmean(vz[:, :, iB], axis=1)
        m_in, a_in, p_in = first_harmonic(tl, d_in, st.period)
        out["inlet_velocity_z"] = {"mean_difference": m_in, "amplitude": a_in, "phase_rad": p_in}
        out["lag_inlet_to_gap_s"] = lag(p_in, out["density"]["phase_rad"], st.period)
        out["lag_inlet_to_gap_periods"] = out["lag_inlet_to_gap_s"] / st.period
    return out


#: traces of the FEM run that get a noise band
BAND_SERIES = ("density_A", "density_B", "pressure_A", "pressure_B", "peak_pressure")


def noise_band(st: FEMSettings, inlet, series: dict) -> dict:
    """The 95 % band of the last period's A/B traces, mean ρ_gap and peak pressure from the DEM sampling noise:
    the FEM rerun on each delete-a-group jackknife replicate g = 1 … G of the harmonic inlet fit
    (coarse_grain/harmonic.py ``group_replicates``), SE² = (G − 1)/G Σ_g (θ_g − θ̄)², half-width t_{G−1, 0.975} SE.
    The replicates start cold and march as long as the main run, so the band is that of the same state."""
    import time

    from scipy import stats

    from pipeline.contracts.inlet_fields import read_inlet_fields
    h = read_inlet_fields(inlet).harmonic
    G = 0 if h is None else h.n_replicates
    if G < 2:
        raise FEMInputError("fem.noise_band: inlet_fields.h5 holds no jackknife replicates (rerun `rollcomp cg` "
                            "with cg.phase_method: harmonic and cg.noise_groups >= 2)")
    c0, w0 = time.process_time(), time.perf_counter()
    t = np.asarray(series["times"])
    n_last = max(1, int(round(st.period / st.flow.dt)))
    last = slice(max(0, len(t) - n_last), None)
    reps = {k: [] for k in BAND_SERIES}
    gap = []
    quiet = replace(st, t_max=None, t_end=float(t[-1]))   # as far as the main run went
    for g in range(G):
        f, _ = _cg_inlet(inlet, replicate=g)
        r = run_settings(quiet, f, None, progress="off")["_series"]
        if len(r["times"]) != len(t):
            raise RuntimeError(f"noise band: replicate {g} recorded {len(r['times'])} steps, the main run {len(t)}")
        for k in BAND_SERIES:
            reps[k].append(np.asarray(r[k], float)[last])
        gap.append(float(np.mean(np.asarray(r["density_gap"], float)[last])))
    q = float(stats.t.ppf(0.975, G - 1))

    def half_width(a):
        a = np.asarray(a, float)
        d = a - a.mean(axis=0)
        return q * np.sqrt((G - 1) / G * np.sum(d * d, axis=0))

    out = {"method": "delete-a-group jackknife over the CG window, the FEM run on each replicate", "replicates": G,
           "level": 0.95, "times_s": t[last].tolist()}
    for k in BAND_SERIES:
        out[f"{k}_half_width"] = half_width(reps[k]).tolist()
        out[f"{k}_replicates"] = np.asarray(reps[k]).tolist()
    out["mean_density_gap_half_width"] = float(half_width(np.asarray(gap)))
    out["peak_pressure_max_half_width_Pa"] = float(half_width([np.max(a) for a in reps["peak_pressure"]]))
    out["cpu_time_s"] = time.process_time() - c0
    out["wall_time_s"] = time.perf_counter() - w0
    return out


def _dem_inlet_rate(path, st: FEMSettings, particle_density: float, n: int = 41, n_t: int = 24) -> dict:
    """The DEM's mass rate through the FEM inlet, in the FEM's units (relative density × m³/s):
    ∫ (ρ_CG/ρ_s) v_z dA over the inlet rectangle (|x| ≤ w_R/2, |y| ≤ h_in), mean over one period (midpoint rule on
    an n × n grid, n_t phases).  The FEM carries ρ_in ∫ v_z dA with ρ_in = 0.30 (thesis 3.2.4), so the two differ by
    the CG solid fraction over ρ_in (docs/notes/2026-12-fem-flow-history.md, "Inlet density and mass flow")."""
    from coarse_grain.keys import InletInterpolator
    from fem.flow.feed_transport import section_grid
    from pipeline.contracts.inlet_fields import read_inlet_fields
    interp = InletInterpolator(read_inlet_fields(path), outside="clamp")
    pts, dA, times = section_grid(st.geometry, feed_plane(st), n, interp.period, n_t)
    pts = pts[:, :2]
    dem, vol = [], []
    for t in times:
        vz = interp.velocity(pts, t)[:, 2]
        phi = interp.mass_density(pts, t) / particle_density
        dem.append(float(np.sum(phi * vz) * dA))
        vol.append(float(np.sum(vz) * dA))
    q_dem, q_vol = float(np.mean(dem)), float(np.mean(vol))
    return {"dem_inlet_mass_rate": q_dem,
            "dem_inlet_solid_fraction_flux_weighted": q_dem / q_vol if q_vol else float("nan"),
            "fem_inlet_mass_rate_nominal": st.flow.inlet_density * q_vol,
            "fem_over_dem_inlet_mass_rate": st.flow.inlet_density * q_vol / q_dem if q_dem else float("nan")}
