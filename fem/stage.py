"""FEM stage: scene + inlet fields -> nip.h5, fields (velocity.bp VTX; density and pressure fields.xdmf), metrics.json.

``run(scene, outdir, inlet=None) -> metrics``: ``inlet`` is the path of ``inlet_fields.h5`` (CG stage) or None for a
uniform inlet (``effects.fem.inlet: uniform``).  The numerical core (fem/nip_run.py) takes a
:class:`~fem.scene_settings.FEMSettings` record; the only scene-aware code is fem/scene_settings.py.  Results are
identical on any number of MPI ranks; files are written on rank 0.

:func:`preflight` runs every check the stage makes before its work that needs no DEM output: the scene's FEM
feasibility (the settings' ranges, the density ceiling above the inlet density) and, for a uniform inlet, the overfeed
estimate. ``run`` calls it first and ``rollcomp check`` calls it too; its messages name scene keys.
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import h5py  # noqa: F401  -- before dolfinx: the dolfinx wheel's HDF5 breaks a later h5py import
import numpy as np

from fem.feeds import cg_inlet, dem_inlet_rate, uniform_inlet
from fem.noise_band import noise_band
from fem.nip_run import run_settings
from fem.scene_settings import FEMInputError, FEMSettings, default_speed, feed_plane, settings_from_scene
from fem.side_to_side import side_to_side_record
from pipeline.atomic import write_json

__all__ = ["preflight", "run"]


def preflight(scene) -> FEMSettings:
    """Raise :class:`FEMInputError` (scene keys) if the stage would refuse ``scene`` before reading its inlet;
    returns the settings.

    Checks the settings (:func:`settings_from_scene`) and, for ``effects.fem.inlet: uniform``, the overfeed
    estimate of ``fem.flow.inlet.check_feed``: the inlet feed must leave through the gap below the density ceiling,
    ρ_in U A_in < ρ_ceiling δ_min w_R ω_R R (A_in: the inlet section at z1). A CG inlet's feed is checked by the
    run, from the CG output.
    """
    st = settings_from_scene(scene)
    if scene.effects.fem.inlet == "uniform":
        g, fl = st.geometry, st.flow
        U = st.uniform_inlet_velocity or default_speed(st)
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


def run(scene, outdir, inlet=None, **overrides) -> dict:
    """Run the FEM stage for a scene; ``inlet``: path of inlet_fields.h5 or None (uniform inlet)."""
    st = preflight(scene)
    if overrides:
        st = replace(st, **overrides)
    dem_rate = None
    if inlet is not None:
        import hashlib
        f, period = cg_inlet(inlet)
        st = replace(st, period=period)
        dem_rate = dem_inlet_rate(inlet, st, float(scene.particles.density))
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
        U = st.uniform_inlet_velocity or default_speed(st)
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
        m["noise_band"] = noise_band(st, inlet, series, Path(outdir) / "checkpoint.npz")
        m["wall_time_s"] += m["noise_band"]["wall_time_s"]
    if series is not None:
        m["side_to_side"] = side_to_side_record(st, series, m.get("noise_band"))
    if outdir is not None:
        write_json(Path(outdir) / "metrics.json", m)
    return m
