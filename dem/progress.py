"""Progress bar (tqdm): simulated time, steps, particle-steps per second, ETA. Quiet when ``CI`` is set or
standard error is not a terminal (unless forced on)."""
from __future__ import annotations

import os
import sys

__all__ = ["Progress", "progress_enabled"]


def progress_enabled(flag=None) -> bool:
    if flag is not None:
        return bool(flag)
    return not os.environ.get("CI") and sys.stderr.isatty()


class Progress:
    def __init__(self, t_end, t0, flag=None):
        self.bar = None
        self.t0 = t0
        if progress_enabled(flag):
            from tqdm import tqdm  # noqa: PLC0415
            self.bar = tqdm(total=float(t_end - t0), unit="s", unit_scale=False, desc="DEM",
                            bar_format="{desc} {percentage:3.0f}%|{bar}| t={n:.4g}/{total:.4g} s "
                                       "[{elapsed}<{remaining}] {postfix}")
        self.last = t0

    def update(self, t, step, particle_steps, wall):
        if self.bar is None:
            return
        self.bar.update(t - self.last)
        self.last = t
        rate = particle_steps / wall if wall > 0 else 0.0
        self.bar.set_postfix_str(f"step {step}, {rate:.3g} particle-steps/s", refresh=False)

    def close(self):
        if self.bar is not None:
            self.bar.close()
