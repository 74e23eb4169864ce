"""Contact laws, one module per piece (LAMMPS-GRANULAR style), composed by :mod:`dem.contact.compose`.

Pieces: normal (``hertz``), tangential (``history``), rolling (``none``, ``cdt``, ``epsd2``).
:mod:`dem.contact.registry` declares each piece's kernel, history size and parameter builder.
"""
from .registry import ContactModel, Piece, NORMAL, TANGENTIAL, ROLLING, register
from .compose import make_pair_kernel

__all__ = ["ContactModel", "Piece", "NORMAL", "TANGENTIAL", "ROLLING", "register", "make_pair_kernel"]
