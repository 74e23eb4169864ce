"""metrics.json of a FEM run: means over the last screw period (step-weighted), the mass budget of the last period
(in − out = storage + clipped) and of each period, the periodic state, and the no-plug checks (feed-zone density,
inlet normal stress, domain mass against fem/nip_estimates.py, peak pressure against the die curve).
Units: SI; mass rates in relative density × m³/s.
"""
from __future__ import annotations

import math

import numpy as np

from fem.flow.march import PERIODIC_RUN, period_checks, settled_run
from fem.johanson import johanson_inputs_from_dpc, nip_angle
from fem.material.die import die_compaction_curve
from fem.nip_estimates import domain_mass_estimates
from fem.scene_settings import FEMSettings

__all__ = ["FeedZoneMonitor", "plug_checks", "feed_needs", "inlet_plane_record", "periodic_stats", "nip_metrics"]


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


def periodic_stats(t, y, period):
    """Mean, amplitude and phase of a least-squares sinusoid with the given period (for metrics)."""
    if len(t) < 4:
        return {"mean": float(np.mean(y)) if len(y) else float("nan"), "amplitude": 0.0}
    A = np.column_stack([np.ones_like(t), np.sin(2 * np.pi * t / period), np.cos(2 * np.pi * t / period)])
    c, *_ = np.linalg.lstsq(A, y, rcond=None)
    return {"mean": float(c[0]), "amplitude": float(np.hypot(c[1], c[2])),
            "phase_rad": float(np.arctan2(c[2], c[1]))}


def nip_metrics(st: FEMSettings, flow, res, feed) -> dict:
    """metrics.json of a run: ``res`` the march record, ``feed`` the feed check (fem/flow/inlet.py)."""
    t = res["times"]
    last = slice(max(0, len(t) - max(1, int(round(st.period / st.flow.dt)))), None)   # last period
    # the length of each step of the last period: a run whose end is not a whole number of steps from its start
    # ends on a shorter step (march.py), so the period means are weighted by the step (the mass budget below
    # closes only then)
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
    # same steps as the mean in- and outflow (in − out = storage + clipped)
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
    ok = reached is not None or settled_run(budget, st)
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
