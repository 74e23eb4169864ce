"""Run settings of the conveyor (``device.procedure`` of the scene, CLI flags) and its input error."""
from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["ConveyorError", "ConveyorSettings"]


class ConveyorError(ValueError):
    """Bad conveyor input: names the parameter, the value and what is allowed."""


@dataclass
class ConveyorSettings:
    """Run settings of the conveyor (defaults from thesis 2.2 where it gives them; the others are documented
    choices, docs/conveyor.md). ``from_scene`` takes them from the scene's ``device.procedure`` keys.

    n_pitches: periodic length L = n_pitches · l (thesis 5); settle_time (s): settling under gravity per round;
    settle_rounds: fill + settle rounds (top-ups refill what compaction frees); transient_time (s): screw running
    before gathering (the thesis gathers after 10 s of steady state); gather_time (s): gathering; snapshot_interval
    (s): 0.05 (thesis); level_window (s): 0.5 (thesis, 10 snapshots); slice_length (m): None = 2 r_P (thesis 2 mm);
    packing_fraction: 0.63 (thesis); dt (s): None = the largest dt the engine's guard allows (rounded down);
    threads: Numba threads; lattice_gap: relative gap of the fill lattice. Time step, restitution, friction and
    the skin come from the scene (``dem.dt``, ``contacts``, ``dem.skin``); ``dt`` here overrides ``dem.dt``.
    """

    n_pitches: int = 5
    settle_time: float = 0.4
    settle_rounds: int = 4
    transient_time: float = 10.0
    gather_time: float = 10.0
    snapshot_interval: float = 0.05
    level_window: float = 0.5
    slice_length: float | None = None
    packing_fraction: float = 0.63
    dt: float | None = None
    threads: int = 1
    lattice_gap: float = 0.02

    @classmethod
    def from_scene(cls, scene, **overrides) -> "ConveyorSettings":
        """Settings from the scene's ``device.procedure`` (units and ranges in the schema, docs/scenes.md), with
        n_pitches = device.screw.length / pitch; keyword overrides (CLI flags, sweep variants) win."""
        pr = scene.device.procedure
        s = scene.device.screw
        kw = dict(n_pitches=max(1, int(round(s.length / s.pitch))), settle_time=pr.settle_time,
                  settle_rounds=pr.settle_rounds, transient_time=pr.transient_time, gather_time=pr.gather_time,
                  snapshot_interval=pr.snapshot_interval, level_window=pr.level_window,
                  slice_length=pr.slice_length, packing_fraction=pr.packing_fraction, lattice_gap=pr.lattice_gap)
        kw.update({k: v for k, v in overrides.items() if v is not None})
        return cls(**kw).validate()

    def validate(self):
        def pos(name, v):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ConveyorError(f"settings.{name} = {v!r}: must be a finite number > 0")
        if not (isinstance(self.n_pitches, int) and self.n_pitches >= 1):
            raise ConveyorError(f"settings.n_pitches = {self.n_pitches!r}: must be an integer >= 1")
        if not (isinstance(self.settle_rounds, int) and self.settle_rounds >= 1):
            raise ConveyorError(f"settings.settle_rounds = {self.settle_rounds!r}: must be an integer >= 1")
        for name in ("settle_time", "gather_time", "snapshot_interval", "level_window"):
            pos(name, getattr(self, name))
        if not (self.transient_time >= 0):
            raise ConveyorError(f"settings.transient_time = {self.transient_time!r}: must be >= 0 s")
        if self.level_window < self.snapshot_interval:
            raise ConveyorError(f"settings.level_window = {self.level_window!r} s: must be >= snapshot_interval "
                                f"= {self.snapshot_interval!r} s")
        if self.gather_time < self.level_window:
            raise ConveyorError(f"settings.gather_time = {self.gather_time!r} s: must be >= level_window = "
                                f"{self.level_window!r} s")
        if self.slice_length is not None:
            pos("slice_length", self.slice_length)
        if self.dt is not None:
            pos("dt", self.dt)
        if not 0 < self.packing_fraction <= 1:
            raise ConveyorError(f"settings.packing_fraction = {self.packing_fraction!r}: must be in (0, 1]")
        if not (isinstance(self.threads, int) and self.threads >= 1):
            raise ConveyorError(f"settings.threads = {self.threads!r}: must be an integer >= 1")
        return self
