"""The sweeps of thesis 2.3 (points over shaft radius, speed, friction and fill) and the checks on their results:
the ω collapse (fig. 2.5), the throughput minimum near ε = ρ_S and the sign of its shift."""
from __future__ import annotations

import math

import numpy as np

from .settings import ConveyorError

__all__ = ["THESIS_SHAFTS", "THESIS_OMEGAS", "THESIS_MU_PC", "SWEEPS", "sweep_points", "sweep_args", "collapse_spread",
           "throughput_minimum", "sweep_checks"]

THESIS_SHAFTS = (0.0075, 0.0095, 0.0115)          # R_S and R_S ± 2 r_P (m), thesis 2.3.2
THESIS_OMEGAS = (26.7, 30.0, 34.3, 40.0, 48.0)    # rpm, fig. 2.5
THESIS_MU_PC = (0.15, 0.25, 0.35, 0.45, 0.55)     # fig. 2.10

SWEEPS = {
    # the thesis' study: 5 pitches, ε from 5 % to 100 % in 5 % steps, 10 s transient + 10 s of data
    "full": dict(settings=dict(n_pitches=5, settle_time=0.5, settle_rounds=4, transient_time=10.0,
                               gather_time=10.0),
                 studies=[dict(shaft_radii=THESIS_SHAFTS, omegas=THESIS_OMEGAS, mu_pc=(0.25,),
                               fills=tuple(round(0.05 * k, 2) for k in range(1, 21))),
                          dict(shaft_radii=(0.0095,), omegas=(48.0,), mu_pc=THESIS_MU_PC,
                               fills=tuple(round(0.05 * k, 2) for k in range(1, 21)))]),
    # reduced to what a shared 2-core machine runs in about an hour at one thread (150-300 s of wall per point,
    # docs/conveyor.md): one pitch, 0.6 s transient + 1 s of data; ε steps of 0.1 around the top of the
    # large shaft (ρ_S = 0.59) for the minimum (and 0.8, full), coarse ε (0.2, 0.6, 1.0) for the others; the ω collapse at 34.3 rpm
    # on two shafts; the two extreme frictions at one fill
    "quick": dict(settings=dict(n_pitches=1, settle_time=0.25, settle_rounds=3, transient_time=0.6,
                                gather_time=1.0),
                  studies=[dict(shaft_radii=(0.0115,), omegas=(48.0,), mu_pc=(0.25,),
                                fills=(0.6, 0.75, 0.8, 0.85, 0.9, 1.0)),
                           dict(shaft_radii=(0.0095,), omegas=(48.0,), mu_pc=(0.25,), fills=(0.6, 0.8, 1.0)),
                           dict(shaft_radii=(0.0075,), omegas=(48.0,), mu_pc=(0.25,), fills=(0.6, 0.8)),
                           dict(shaft_radii=(0.0115, 0.0075), omegas=(34.3,), mu_pc=(0.25,), fills=(0.8,)),
                           dict(shaft_radii=(0.0095,), omegas=(48.0,), mu_pc=(0.15, 0.55), fills=(0.8,))]),
}


def _fmt(x) -> str:
    return f"{float(x):g}"


def sweep_points(name: str) -> list[dict]:
    """Distinct sweep points of the named sweep: dicts of strings rs (m), mu, rpm, fill (wildcard values)."""
    if name not in SWEEPS:
        raise ConveyorError(f"sweep = {name!r}: allowed {sorted(SWEEPS)}")
    seen, out = set(), []
    for d in SWEEPS[name]["studies"]:
        for rs in d["shaft_radii"]:
            for mu in d["mu_pc"]:
                for w in d["omegas"]:
                    for f in d["fills"]:
                        key = (_fmt(rs), _fmt(mu), _fmt(w), _fmt(f))
                        if key not in seen:
                            seen.add(key)
                            out.append(dict(zip(("rs", "mu", "rpm", "fill"), key)))
    return out


def sweep_args(name: str) -> str:
    """CLI flags of the named sweep's run settings (``--n-pitches 1 --settle-time 0.3 ...``)."""
    if name not in SWEEPS:
        raise ConveyorError(f"sweep = {name!r}: allowed {sorted(SWEEPS)}")
    return " ".join(f"--{k.replace('_', '-')} {v}" for k, v in SWEEPS[name]["settings"].items())


def collapse_spread(points, mu_pc=None) -> dict:
    """Fig. 2.5 linearity: for every (R_S, ε) measured at more than one ω, the spread (max − min)/mean of
    ⟨V̇⟩/ω over the speeds. Returns dict(max=..., per=[(R_S, ε, spread, n_ω)])."""
    groups = {}
    for p in points:
        if mu_pc is not None and abs(p["mu_pc"] - mu_pc) > 1e-9:
            continue
        groups.setdefault((round(p["R_S"], 6), round(p["epsilon"], 6), round(p["mu_pc"], 6)), []).append(
            p["throughput_per_omega"])
    per = []
    for (rs, eps, _), v in sorted(groups.items()):
        v = np.asarray(v)
        if len(v) > 1 and abs(v.mean()) > 0:
            per.append((rs, eps, float((v.max() - v.min()) / abs(v.mean())), len(v)))
    return dict(max=max((q[2] for q in per), default=math.nan), per=per)


def throughput_minimum(points, R_S, mu_pc=0.25) -> dict:
    """Interior local minima of the ω-averaged ⟨V̇⟩/ω against ε for one shaft (a point lower than both
    neighbours). Returns dict(eps=[...], rho_S, curve=(ε list, V̇/ω list))."""
    by_eps = {}
    for p in points:
        if abs(p["R_S"] - R_S) < 1e-9 and abs(p["mu_pc"] - mu_pc) < 1e-9:
            by_eps.setdefault(round(p["epsilon"], 6), []).append(p["throughput_per_omega"])
    e = np.array(sorted(by_eps))
    v = np.array([np.mean(by_eps[k]) for k in e])
    mins = [float(e[i]) for i in range(1, len(e) - 1) if v[i] < v[i - 1] and v[i] < v[i + 1]]
    rc = next((p["R_C"] for p in points), math.nan)
    return dict(eps=mins, rho_S=R_S / rc, curve=(e.tolist(), v.tolist()))


def sweep_checks(points) -> dict:
    """The issue's checks on a sweep: ω collapse within 5 %, local minimum near ε = ρ_S, sign of its shift."""
    col = collapse_spread(points)
    shafts = sorted({round(p["R_S"], 6) for p in points if abs(p["mu_pc"] - 0.25) < 1e-9})
    mins = {f"{rs:g}": throughput_minimum(points, rs) for rs in shafts}
    first = {k: (m["eps"][0] if m["eps"] else None) for k, m in mins.items()}
    known = [(float(k), v) for k, v in first.items() if v is not None]
    shift_sign = None
    if len(known) >= 2:
        known.sort()
        d = np.diff([v for _, v in known])
        shift_sign = "thesis (larger shaft, minimum further right)" if np.all(d > 0) else \
            ("opposite" if np.all(d < 0) else "mixed")
    return dict(collapse_max_spread=col["max"], collapse_within_5pc=bool(col["max"] <= 0.05)
                if math.isfinite(col["max"]) else None, collapse=col["per"],
                minima={k: dict(eps=m["eps"], rho_S=m["rho_S"], curve=m["curve"]) for k, m in mins.items()},
                minimum_shift=shift_sign)
