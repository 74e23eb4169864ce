"""Progress of one ``Simulation.run`` call: simulated time, steps, particle-steps per second, ETA.

A thin adapter on :class:`pipeline.progress.StageProgress` (the one display rule: a bar on a terminal, periodic
lines in logs, nothing in CI). A caller that owns a longer display (the B050H stage, over all its phases) passes
``progress="off"`` to ``Simulation.run`` so that its chunks draw nothing of their own.
"""
from __future__ import annotations

from pipeline.progress import StageProgress, progress_enabled, progress_mode

__all__ = ["Progress", "progress_enabled", "progress_mode"]


class Progress:
    def __init__(self, t_end, t0, flag=None):
        self.display = StageProgress(t_end, t0=t0, stage="DEM", flag=flag)
        self.mode = self.display.mode

    def update(self, t, step, particle_steps, wall):
        rate = particle_steps / wall if wall > 0 else 0.0
        self.display.update(t, info=f"step {step}, {rate:.3g} particle-steps/s")

    def close(self):
        self.display.close(done=self.display.t >= self.display.total)
