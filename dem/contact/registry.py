"""Registry of contact-law pieces: name -> kernel, history size, parameter builder.

A contact model is one piece per slot, composed in the fixed order normal -> tangential -> rolling
(:func:`dem.contact.compose.make_pair_kernel`). Kernel signatures per slot:

* normal:     ``force(P, a, b, δ, v_n, R*, m*, hist, k, off) -> (F_n, F_n_elastic)``
* tangential: ``force(P, a, b, δ, R*, m*, F_n, n_x, n_y, n_z, v_tx, v_ty, v_tz, hist, k, off, dt) -> F_t (3)``
* rolling:    ``torque(P, a, b, δ, R*, F_n, F_el, n_x, n_y, n_z, ω_x, ω_y, ω_z, hist, k, off, dt) -> M_i (3)``

``P`` is the piece's params record, an (n_mat, n_mat, k) float array built by ``params(CompiledMaterials)``;
``hist[k, off:off + HISTORY]`` is the piece's slice of the contact history row ``k``.

Hook for ``cohesion: elastoplastic`` (Luding's hysteretic normal force, thesis eq. 4.1/5.1): write
``dem/contact/normal_elastoplastic.py`` with the *normal* signature above (its history, e.g. δ_max, lives in its own
``hist`` slice: set ``HISTORY`` accordingly; F_n may be negative = adhesive, F_n_elastic is what CDT rolling uses),
then ``register("normal", "elastoplastic", Piece(module.force, module.HISTORY, module.params))`` and select it with
``ContactModel(normal="elastoplastic")``. Its params builder may read extra per-pair tables from the materials record.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from ..materials import DemInputError
from . import normal_hertz, rolling_cdt, rolling_epsd2, rolling_none, tangential_history

__all__ = ["Piece", "ContactModel", "NORMAL", "TANGENTIAL", "ROLLING", "register"]


@dataclass(frozen=True)
class Piece:
    kernel: Callable        # @njit kernel with the slot's signature
    history: int            # number of history doubles per contact
    params: Callable        # CompiledMaterials -> (n, n, k) float array


NORMAL: dict[str, Piece] = {"hertz": Piece(normal_hertz.force, normal_hertz.HISTORY, normal_hertz.params)}
TANGENTIAL: dict[str, Piece] = {
    "history": Piece(tangential_history.force, tangential_history.HISTORY, tangential_history.params)}
ROLLING: dict[str, Piece] = {
    "none": Piece(rolling_none.torque, rolling_none.HISTORY, rolling_none.params),
    "cdt": Piece(rolling_cdt.torque, rolling_cdt.HISTORY, rolling_cdt.params),
    "epsd2": Piece(rolling_epsd2.torque, rolling_epsd2.HISTORY, rolling_epsd2.params),
}
_SLOTS = {"normal": NORMAL, "tangential": TANGENTIAL, "rolling": ROLLING}


def register(slot: str, name: str, piece: Piece) -> None:
    """Add a piece (e.g. ``register("normal", "elastoplastic", ...)``)."""
    if slot not in _SLOTS:
        raise DemInputError(f"contact slot {slot!r} unknown; allowed: {sorted(_SLOTS)}")
    _SLOTS[slot][name] = piece


@dataclass(frozen=True)
class ContactModel:
    """The scene's contact effects: ``normal`` (hertz), ``tangential`` (history), ``rolling`` (none|cdt|epsd2)."""

    normal: str = "hertz"
    tangential: str = "history"
    rolling: str = "none"

    def __post_init__(self):
        for slot in _SLOTS:
            name = getattr(self, slot)
            if name not in _SLOTS[slot]:
                raise DemInputError(f"contact model {slot} = {name!r}; allowed: {sorted(_SLOTS[slot])}")

    def pieces(self):
        return NORMAL[self.normal], TANGENTIAL[self.tangential], ROLLING[self.rolling]

    def history_layout(self):
        """(offset normal, offset tangential, offset rolling, total history size)."""
        n, t, r = self.pieces()
        return 0, n.history, n.history + t.history, n.history + t.history + r.history

    def params(self, mat):
        """Tuple of the three params records for these materials."""
        n, t, r = self.pieces()
        return n.params(mat), t.params(mat), r.params(mat)
