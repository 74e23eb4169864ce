"""LIGGGHTS 3.8 back end of the DEM stage: deck writer, runner, reference cases, dense-bed benchmark deck, and
conversion of LIGGGHTS dumps into the particles.h5 / throughput.h5 contracts."""

from .deck import Deck, DeckError, UnsupportedByLiggghts
from .runner import LiggghtsFailed, LiggghtsNotFound, find_liggghts, run_liggghts
from .scene import run_scene, scene_deck

__all__ = ["Deck", "DeckError", "UnsupportedByLiggghts", "LiggghtsFailed", "LiggghtsNotFound", "find_liggghts",
           "run_liggghts", "run_scene", "scene_deck"]
