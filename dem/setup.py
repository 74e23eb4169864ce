"""The DEM run's params record: :class:`DemSetup` and its parts (initial particles, insertion, removal, periodic
axis, callbacks), SI units. :class:`dem.engine.Simulation` runs it; docs/dem-engine.md walks through it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from .contact import ContactModel
from .materials import DemInputError, MaterialTable
from .timestep import HERTZ_FRACTION, RAYLEIGH_FRACTION

__all__ = ["Particles", "Insertion", "Removal", "Periodic", "Callback", "DemSetup"]


@dataclass
class Particles:
    """Initial particles: position (N,3) m, radius (N,) m, material (N,) int; velocity/omega default 0."""

    position: np.ndarray
    radius: np.ndarray
    material: np.ndarray | int = 0
    velocity: np.ndarray | None = None
    omega: np.ndarray | None = None
    ids: np.ndarray | None = None


@dataclass
class Insertion:
    """Rate-based insertion of non-overlapping spheres in the box [lo, hi] (m), from ``t_start`` to ``t_end`` (s).

    ``rate`` particles per second; radii uniform in r_mean (1 ± r_spread); initial ``velocity`` (m/s);
    the seed comes from :attr:`DemSetup.seed`. Particles that find no free place are retried later
    (``deficit``).
    """

    lo: Sequence[float]
    hi: Sequence[float]
    rate: float
    r_mean: float
    r_spread: float = 0.0
    material: int = 0
    velocity: Sequence[float] = (0.0, 0.0, 0.0)
    t_start: float = 0.0
    t_end: float = math.inf
    attempts: int = 50


@dataclass
class Removal:
    """Particles whose centre lies in the box [lo, hi] (m) are removed (outlet)."""

    lo: Sequence[float]
    hi: Sequence[float]


@dataclass
class Periodic:
    """Periodic boundary along z over [z0, z0 + length) (m)."""

    z0: float
    length: float


@dataclass
class Callback:
    """``fn(sim)`` called every ``every`` steps (after the step); return ``"stop"`` to end the run."""

    every: int
    fn: Callable


@dataclass
class DemSetup:
    """Everything a DEM run needs (SI units). See docs/dem-engine.md for a walk-through."""

    materials: MaterialTable
    dt: float
    particles: Particles | None = None
    contact: ContactModel = field(default_factory=ContactModel)
    gravity: Sequence[float] = (0.0, -9.81, 0.0)
    walls: object = None                    # dem.walls.WallSet or its compiled WallArrays
    periodic: Periodic | None = None
    insertion: list = field(default_factory=list)
    removal: list = field(default_factory=list)
    exchange_every: int = 200               # steps between insertion/removal passes
    skin: float | None = None               # m; default 0.3 × largest radius known at setup
    threads: int = 1
    seed: int = 0
    v_max: float = 1.0                      # m/s, expected largest impact speed (time-step guard)
    rayleigh_fraction: float = RAYLEIGH_FRACTION
    hertz_fraction: float = HERTZ_FRACTION
    dt_override: bool = False
    max_overlap: float = 0.1                # stop when an overlap exceeds this fraction of the smaller radius
    check_every: int = 100                  # steps between non-finite checks
    checkpoint_path: str | None = None
    checkpoint_every: float | None = None   # s of simulated time
    progress: bool | None = None            # None: on when stderr is a TTY and CI is unset

    def validate(self):
        if self.threads < 1:
            raise DemInputError(f"threads = {self.threads!r}: must be >= 1")
        if self.skin is not None and not self.skin > 0:
            raise DemInputError(f"skin = {self.skin!r}: must be > 0 m")
        if len(tuple(self.gravity)) != 3:
            raise DemInputError(f"gravity = {self.gravity!r}: must have 3 components (m/s^2)")
        if self.periodic is not None and not self.periodic.length > 0:
            raise DemInputError(f"periodic.length = {self.periodic.length!r}: must be > 0 m")
        if not 0 < self.max_overlap < 1:
            raise DemInputError(f"max_overlap = {self.max_overlap!r}: must be in (0, 1)")
        for k, ins in enumerate(self.insertion):
            if not ins.rate >= 0:
                raise DemInputError(f"insertion[{k}].rate = {ins.rate!r}: must be >= 0 1/s")
            if not ins.r_mean > 0 or not 0 <= ins.r_spread < 1:
                raise DemInputError(f"insertion[{k}]: r_mean = {ins.r_mean!r} must be > 0, r_spread = "
                                    f"{ins.r_spread!r} in [0, 1)")
            if np.any(np.asarray(ins.hi, float) <= np.asarray(ins.lo, float)):
                raise DemInputError(f"insertion[{k}]: box lo = {ins.lo} must be below hi = {ins.hi}")
