"""FT4-like confined uniaxial compression of a cohesive bed (thesis 4.2, 4.5.2, 4.7.3 and fig. 4.4).

A cylindrical casing of radius R = 1.25 cm (axis along y, gravity −y) on a flat base; spheres of mean radius r
(λ = R/r, ±10 % uniform) are placed on a lattice, settle under gravity, and those above H0 = 1.9 cm are removed
(as the thesis does). A flat piston (a plane wall, normal −y) then comes down and is servo-controlled through a
sequence of target pressures (the thesis' 16 steps 5, 6, …, 10, 8, 6, 8, 10, 9, …, 5, 0 kPa, or a short one),
holding each plateau. Pressure on the piston (eq. 4.17): P = Σ_i F_n,i / (π R²), summed over the particle–piston
contacts with the same elasto-plastic law (and history) the engine applies.

Output: the trace (t, piston height h, P) and the plateau points (P_i, Δ̂_i), Δ̂ = (h_ref − h)/H0 with h_ref the
height where P first reaches 0.05 P_max on loading (the thesis shifts its data the same way). The plastic set is
Δ̂_0, the compression left when the piston has come back to P ≈ 0. Eq. 4.11 predicts the elastic recovery
(Δ̂_max − Δ̂_0)/Δ̂_max ≈ k̂_p / k̂_e with k̂_e = k̂_p + (1 − k̂_p)² Δ̂_max/φ (eq. 4.12, ≤ 1).

Stiffness scaling with the particle size: the thesis' values hold for r_ref = 0.3125 mm; a bed of larger spheres
with k ∝ r has the same P(Δ̂) (eq. 4.10: P ≈ N_S k_p r Δ̂ / S with N_S/S ∝ 1/r²), so ``stiffness_scaling=True``
multiplies k_p, k_e^max, k_c by r / r_ref. Walls (base, casing, piston) use the same k_p, k_e^max, φ without
adhesion (k_c = 0), so the piston can lift off.

Public API: :class:`UniaxialSpec`, :func:`run_uniaxial` → :class:`UniaxialResult` (``analysis()``,
``plateaus``), :func:`plot_uniaxial`. Units SI.
"""
from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field

import numpy as np
from numba import njit

import dem.walls as W
from dem.contact import ContactModel
from dem.contact import normal_elastoplastic as ep
from dem.engine import Simulation
from dem.setup import Callback, DemSetup, Particles
from dem.kernels import MAX_WALL_CONTACTS
from dem.materials import DemInputError, Material

__all__ = ["UniaxialSpec", "UniaxialResult", "run_uniaxial", "plot_uniaxial", "THESIS_PRESSURES"]

# thesis 4.7.1: 5 → 10 kPa in 1 kPa steps, two 2 kPa decompressions, two 2 kPa compressions, five 1 kPa
# decompressions, then unloading to zero (16 points)
THESIS_PRESSURES = tuple(1e3 * p for p in (5, 6, 7, 8, 9, 10, 8, 6, 8, 10, 9, 8, 7, 6, 5, 0))
R_REF = 3.125e-4          # m, the thesis' calibration particle radius (Table 4.1)


@dataclass
class UniaxialSpec:
    """Parameters of the test (SI). Defaults: thesis Table 4.1 / 4.5 (MCC), λ = 10 for a laptop-size bed."""

    R: float = 0.0125                  # casing radius (m)
    H0: float = 0.019                  # bed height (m)
    lam: float = 10.0                  # R / r
    polydispersity: float = 0.10       # radii uniform in r (1 ± this)
    density: float = 1560.0            # kg/m^3 (MCC true density, thesis 1.44-1.69 g/cm^3)
    youngs: float = 1.0e7              # Pa, only for the Mindlin tangential spring and the engine's guard
    k_e_max: float = 5.0e3             # N/m at r_ref (Table 4.1)
    kp_hat: float = 4.92e-2            # k_p / k_e^max, MCC (Table 4.5)
    kc_hat: float = 9.57e-3            # k_c / k_e^max, MCC (Table 4.5)
    phi: float = 0.137                 # plasticity depth, MCC (Table 4.5)
    restitution: float = 0.5           # Table 4.1
    mu: float = 0.243                  # sliding friction, MCC (Table 4.5); walls the same (thesis 4.4)
    mu_roll: float = 0.1               # rolling friction (Table 4.1), CDT
    stiffness_scaling: bool = True     # k ∝ r / r_ref
    pressures: tuple = THESIS_PRESSURES
    dt_fraction: float = 1.0 / 20.0    # dt = fraction × π sqrt(m*_min / k_e^max)
    settle_time: float = 0.25          # s, at most (stops when settled)
    piston_speed: float | None = None  # m/s, the servo's largest speed; None: 1e-4 r_min/dt (thesis 4.7.3)
    approach_speed: float = 0.3        # m/s, piston travel to the bed top
    hold_time: float = 0.01            # s per plateau after the target is first reached
    max_step_time: float = 0.12        # s per plateau at most
    control_every: int = 25            # steps between servo updates
    seed: int = 4
    threads: int = 1

    @classmethod
    def quick(cls) -> "UniaxialSpec":
        """CI size: λ = 6 (≈ 150 spheres), four pressure steps."""
        return cls(lam=6.0, pressures=(5e3, 10e3, 5e3, 0.0), settle_time=0.15, hold_time=0.006,
                   max_step_time=0.12)

    @classmethod
    def ci(cls) -> "UniaxialSpec":
        """Smallest meaningful bed for CI: λ = 5 (≈ 75 spheres), dt = t_c/10, load to 10 kPa and back to 0."""
        return cls(lam=5.0, dt_fraction=0.1, pressures=(10e3, 0.0), settle_time=0.1, hold_time=0.004,
                   max_step_time=0.25)

    def as_dict(self) -> dict:
        d = asdict(self)
        d["pressures"] = list(self.pressures)
        return d

    @property
    def r(self) -> float:
        return self.R / self.lam

    def stiffnesses(self):
        """(k_p, k_e^max, k_c) in N/m for this particle size."""
        s = self.r / R_REF if self.stiffness_scaling else 1.0
        kem = self.k_e_max * s
        return self.kp_hat * kem, kem, self.kc_hat * kem

    def validate(self):
        for name in ("R", "H0", "lam", "density", "k_e_max", "kp_hat", "phi", "settle_time", "hold_time",
                     "max_step_time") + (("piston_speed",) if self.piston_speed is not None else ()):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise DemInputError(f"uniaxial: {name} = {v!r}, must be a finite number > 0")
        if not 0 < self.kp_hat <= 1 or not 0 <= self.kc_hat:
            raise DemInputError(f"uniaxial: kp_hat = {self.kp_hat!r} must be in (0, 1], kc_hat = {self.kc_hat!r} "
                                ">= 0")
        if not 2.0 <= self.lam <= 80.0:
            raise DemInputError(f"uniaxial: lam = R/r = {self.lam!r}, allowed 2..80")
        if len(self.pressures) < 2 or max(self.pressures) <= 0 or any(p < 0 for p in self.pressures):
            raise DemInputError(f"uniaxial: pressures = {self.pressures!r}: need >= 2 targets >= 0 Pa, one > 0")


@dataclass
class UniaxialResult:
    spec: UniaxialSpec
    t: np.ndarray                      # s
    h: np.ndarray                      # piston height (m)
    P: np.ndarray                      # piston pressure (Pa)
    target: np.ndarray                 # target pressure at each sample (Pa)
    plateaus: list = field(default_factory=list)   # (P_target, P_mean, h_mean) per step
    n_particles: int = 0
    wall_time: float = 0.0

    def analysis(self) -> dict:
        """Δ̂ trace and the plastic set, slopes and the eq. 4.11/4.12 prediction."""
        s = self.spec
        # first loading: the samples before the target first decreases; its end (the P_max plateau, where the
        # bed has crept to its largest compression) is the Δ̂_max point, where the first unloading starts
        dec = np.nonzero(np.diff(self.target) < 0)[0]
        imax = int(dec[0]) if len(dec) else len(self.P) - 1
        ppk = float(self.P[imax])
        load = np.nonzero(self.P[:imax + 1] >= 0.05 * ppk)[0]
        if ppk <= 0 or len(load) == 0:
            raise RuntimeError("uniaxial: no pressure on the piston at the end of the first loading")
        h_ref = self.h[load[0]]
        dh = (h_ref - self.h) / s.H0
        dmax = float(dh[imax])
        d0 = float(dh[-1])                                   # plastic set: the last plateau (target 0)
        # secant slopes (Pa per unit Δ̂): loading from the first 0.5 P_max sample to Δ̂_max, first unloading from
        # Δ̂_max to the first sample at or below 0.5 P_max
        il = int(np.argmax(self.P[:imax + 1] >= 0.5 * ppk))
        slope_l = (self.P[imax] - self.P[il]) / (dh[imax] - dh[il]) if dh[imax] > dh[il] else float("nan")
        after = np.nonzero((np.arange(len(self.P)) > imax) & (self.P <= 0.5 * ppk))[0]
        slope_u = float("nan")
        if len(after) and dh[imax] > dh[after[0]]:
            iu = after[0]
            slope_u = (self.P[imax] - self.P[iu]) / (dh[imax] - dh[iu])
        ke_hat = min(1.0, s.kp_hat + (1 - s.kp_hat) ** 2 * max(dmax, 0.0) / s.phi)
        return {"delta_hat": dh, "h_ref": float(h_ref), "delta_max_hat": dmax, "delta0_hat": d0,
                "k_e_hat_eq412": ke_hat, "recovery_pred": s.kp_hat / ke_hat,
                "recovery_meas": (dmax - d0) / dmax if dmax > 0 else float("nan"),
                "slope_loading": float(slope_l), "slope_unloading": float(slope_u), "p_peak": ppk,
                "n_particles": int(self.n_particles)}


@njit(cache=True)
def _piston_force(x, v, r, m, mat, wc_start, wc_w, wkey, whist, w, b, h, vwall_y, Pn, S):
    """Σ F_n over the contacts of the particles with the piston plane y = h (normal −y), same law as the engine."""
    scratch = np.zeros((1, whist.shape[1]))
    total = 0.0
    for i in range(x.shape[0]):
        d = r[i] - (h - x[i, 1])
        if d <= 0.0:
            continue
        for c in range(wc_start[i], wc_start[i + 1]):
            if wc_w[c] != w:
                continue
            for s in range(S):
                if wkey[c * S + s] >= 0:
                    for q in range(whist.shape[1]):
                        scratch[0, q] = whist[c * S + s, q]
                    vn = -(v[i, 1] - vwall_y)
                    fn, _ = ep.force(Pn, mat[i], b, d, vn, r[i], m[i], scratch, 0, 0)
                    total += fn
    return total


def _lattice(spec, rng, n_target):
    """Body-centred lattice positions inside the casing (layers a/√2 apart, every other layer shifted by a/2),
    bottom up, ``n_target`` of them; returns (positions, top height)."""
    rmax = spec.r * (1 + spec.polydispersity)
    a = 2.02 * rmax
    rc = spec.R - rmax * 1.01
    pts = []
    y = rmax * 1.01
    k = 0
    while sum(len(p) for p in pts) < n_target:
        off = 0.5 * a * (k % 2)
        g = np.arange(-rc + off, rc + 1e-12, a)
        X, Z = np.meshgrid(g, g, indexing="ij")
        keep = X ** 2 + Z ** 2 <= rc ** 2
        jit = rng.uniform(-0.005, 0.005, size=(int(keep.sum()), 2)) * a
        pts.append(np.column_stack([X[keep] + jit[:, 0], np.full(int(keep.sum()), y), Z[keep] + jit[:, 1]]))
        y += a / math.sqrt(2.0)
        k += 1
    return np.concatenate(pts)[:n_target], y


def run_uniaxial(spec: UniaxialSpec | None = None, progress: bool = False) -> UniaxialResult:
    """Run the test; see the module docstring."""
    spec = spec or UniaxialSpec()
    spec.validate()
    w0 = time.perf_counter()
    rng = np.random.default_rng(spec.seed)
    r = spec.r
    k_p, k_e_max, k_c = spec.stiffnesses()
    S_area = math.pi * spec.R ** 2
    # particles: ζ = 0.60 of the casing volume (thesis 4.5.1) plus 25 % to remove after settling
    v_mean = 4.0 / 3.0 * math.pi * r ** 3 * (1 + spec.polydispersity ** 2)
    n_target = int(1.25 * 0.60 * S_area * spec.H0 / v_mean)
    pos, y_top = _lattice(spec, rng, n_target)
    rad = r * (1 + spec.polydispersity * (2 * rng.random(len(pos)) - 1))
    mt = ep.CohesiveMaterialTable()
    mt.add(Material("powder", spec.youngs, 0.3, spec.density))
    mt.add(Material("steel", 1.8e11, 0.3, 7800.0))
    mt.set_pair(0, 0, restitution=spec.restitution, mu_slide=spec.mu, mu_roll=spec.mu_roll)
    mt.set_pair(0, 1, restitution=spec.restitution, mu_slide=spec.mu, mu_roll=spec.mu_roll)
    mt.set_cohesion(0, 0, k_p=k_p, k_e_max=k_e_max, k_c=k_c, phi=spec.phi)
    mt.set_cohesion(0, 1, k_p=k_p, k_e_max=k_e_max, k_c=0.0, phi=spec.phi)
    y_piston0 = y_top + 2 * r
    ws = W.WallSet()
    ws.add_plane((0, 0, 0), (0, 1, 0), material=1, name="base")
    ws.add_cylinder((0, 0, 0), (0, 1, 0), spec.R, 0.0, y_piston0 + 4 * r, inner=True, material=1, name="casing")
    w_piston = ws.add_plane((0, y_piston0, 0), (0, -1, 0), material=1, name="piston")
    m_min = spec.density * 4.0 / 3.0 * math.pi * (r * (1 - spec.polydispersity)) ** 3
    dt = spec.dt_fraction * ep.contact_time(k_e_max, m_min / 2.0)
    model = ContactModel(normal="elastoplastic", rolling="cdt")
    sim = Simulation(DemSetup(materials=mt, dt=dt, particles=Particles(pos, rad, 0), contact=model,
                              gravity=(0.0, -9.81, 0.0), walls=ws, v_max=1.0, max_overlap=0.6,
                              threads=spec.threads, seed=spec.seed, progress=progress))
    walls = sim.walls
    e_stop = 1e-4 * float(np.mean(sim.mass)) * 9.81 * r * sim.n      # settled: KE below this (J)

    def settled(s_):
        return "stop" if s_.t > 0.02 and s_.kinetic_energy() < e_stop else None

    sim.run(spec.settle_time, callbacks=[Callback(200, settled)])
    sim.remove_particles(sim.position[:, 1] > spec.H0)
    top = float(np.max(sim.position[:, 1] + sim.radius))
    Pn = sim.P[0]
    S = MAX_WALL_CONTACTS

    state = dict(h=y_piston0, v=0.0, t_set=sim.t)

    def height(t):
        return state["h"] + state["v"] * (t - state["t_set"])

    def set_speed(s_, vy):
        state["h"] = height(s_.t)
        state["t_set"] = s_.t
        state["v"] = vy
        W.set_velocity(walls, w_piston, (0.0, vy, 0.0), s_.t)

    def pressure(s_):
        wc_start, wc_w, wkey, whist, _ = s_.WC
        return _piston_force(s_.position, s_.velocity, s_.radius, s_.mass, s_.material, wc_start, wc_w, wkey,
                             whist, w_piston, 1, height(s_.t), state["v"], Pn, S) / S_area

    pmax = max(spec.pressures)
    v_servo = spec.piston_speed if spec.piston_speed is not None else 1e-4 * r * (1 - spec.polydispersity) / dt
    gain = v_servo / (0.3 * pmax)          # full speed beyond 30 % error; calm on the stiff unloading branch

    # approach: fast down to just above the bed top, on at a tenth of that speed to the first contact, then the
    # servo steps (the loose top layer is crossed at the servo speed)
    set_speed(sim, -spec.approach_speed)
    sim.run(sim.t + max(0.0, (y_piston0 - (top + 0.05 * r))) / spec.approach_speed)
    set_speed(sim, -0.1 * spec.approach_speed)

    def touched(s_):
        return "stop" if pressure(s_) > 0.0 else None

    sim.run(sim.t + 0.3 * spec.H0 / (0.1 * spec.approach_speed), callbacks=[Callback(spec.control_every, touched)])
    set_speed(sim, 0.0)
    rec_t, rec_h, rec_P, rec_T = [], [], [], []
    plateaus = []
    for target in spec.pressures:
        st = dict(reached=None, t0=sim.t, samples=[])

        def servo(s_, target=target, st=st):
            P = pressure(s_)
            h = height(s_.t)
            rec_t.append(s_.t)
            rec_h.append(h)
            rec_P.append(P)
            rec_T.append(target)
            err = target - P
            tol = 0.02 * pmax if target > 0.0 else 0.005 * pmax
            if st["reached"] is None and abs(err) < tol:
                st["reached"] = s_.t
            if st["reached"] is not None:
                st["samples"].append((P, h))
                if s_.t - st["reached"] >= spec.hold_time:
                    return "stop"
            if s_.t - st["t0"] > spec.max_step_time:
                return "stop"
            vy = -float(np.clip(gain * err, -v_servo, v_servo))
            set_speed(s_, vy)
            return None

        sim.run(sim.t + spec.max_step_time + spec.hold_time, callbacks=[Callback(spec.control_every, servo)])
        smp = np.array(st["samples"]) if st["samples"] else np.array([[rec_P[-1], rec_h[-1]]])
        half = smp[len(smp) // 2:]
        plateaus.append((float(target), float(half[:, 0].mean()), float(half[:, 1].mean())))
    res = UniaxialResult(spec, np.array(rec_t), np.array(rec_h), np.array(rec_P), np.array(rec_T), plateaus,
                         n_particles=sim.n, wall_time=time.perf_counter() - w0)
    if not np.all(np.isfinite(res.P)):
        raise RuntimeError("uniaxial: non-finite piston pressure")
    return res


def plot_uniaxial(res: UniaxialResult, path=None, ax=None):
    """Pressure against Δ̂ (trace and plateau points); returns the matplotlib figure."""
    import matplotlib  # matplotlib: only for the plot
    if ax is None:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # matplotlib
    a = res.analysis()
    if ax is None:
        fig, ax = plt.subplots(figsize=(5, 3.6))
    else:
        fig = ax.figure
    ax.plot(a["delta_hat"], res.P / 1e3, lw=0.8, label="DEM trace")
    hp = np.array([p[2] for p in res.plateaus])
    Pp = np.array([p[1] for p in res.plateaus])
    ax.plot((a["h_ref"] - hp) / res.spec.H0, Pp / 1e3, "o", ms=4, label="plateaus")
    ax.axvline(a["delta0_hat"], color="k", ls=":", lw=0.8, label=f"plastic set Δ̂0 = {a['delta0_hat']:.3g}")
    ax.set_xlabel("relative compression Δ̂ = Δ/H0 (-)")
    ax.set_ylabel("piston pressure P (kPa)")
    ax.set_title(f"FT4-like compression, N = {res.n_particles}, φ = {res.spec.phi:g}, k̂p = {res.spec.kp_hat:g}",
                 fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=130)
    return fig
