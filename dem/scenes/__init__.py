"""DEM scenes: device builders from scene parameters, the run phases and their monitors.

* :mod:`dem.scenes.b050h` - geometry of the Komarek B050H press (parts, derived dimensions, free volume);
* :mod:`dem.scenes.walls` - the parts as dem.walls walls with the engine binding and phase switches;
* :mod:`dem.scenes.prefill` - geometric pre-fill and hopper top-up (non-overlapping placement);
* :mod:`dem.scenes.monitors` - plane-crossing volume throughput, steady-state detector, overlap watch;
* :mod:`dem.scenes.phases` - the loading / transient / steady / gathering driver.
* :mod:`dem.scenes.b050h_stl` - the press's parts as STL files (``python -m dem.scenes.b050h_stl``).
"""

__all__ = ["b050h", "walls", "prefill", "monitors", "phases", "window_cylinder"]
