"""Effects registry: the one place that lists the physical effects a scene may switch on, per stage.

A scene declares its effects under ``effects.<stage>.<name>``; the stages read them from the validated scene
(``scene.effects``) and compile or run only what is declared (architecture principle 1). This table is the source
of the scene schema's allowed values and of docs/effects.md (``rollcomp effects --markdown``).
"""
from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Effect", "EFFECTS", "effects_markdown"]


@dataclass(frozen=True)
class Effect:
    stage: str          # "dem" | "fem"
    name: str
    choices: tuple      # allowed values (strings or booleans)
    default: object
    doc: str


EFFECTS: tuple[Effect, ...] = (
    Effect("dem", "rolling_friction", ("cdt", "epsd2", "none"), "cdt",
           "Rolling resistance torque: constant directional torque (CDT, LIGGGHTS rolling_model_cdt) or the "
           "elastic-plastic spring-dashpot EPSD2 (spring only); `none` compiles no rolling term."),
    Effect("dem", "cohesion", ("none", "elastoplastic"), "none",
           "Normal force law: plain Hertz (`none`) or Luding's elasto-plastic adhesive law (thesis eqs. 4.1-4.3 = "
           "5.1, 5.3, 5.4) with loading stiffness k_p, unloading k_e(δmax), adhesion k_c."),
    Effect("dem", "walls", ("analytic", "mesh"), "analytic",
           "Device walls as exact analytic surfaces (default) or as the same geometry triangulated (STL)."),
    Effect("dem", "periodic", (False, True), False,
           "Periodic boundary along the screw axis z (chapter-2 conveyor); no insertion or removal then."),
    Effect("dem", "insertion", (True, False), True,
           "Rate-based particle insertion in the hopper (off for a pre-filled or periodic scene)."),
    Effect("dem", "rolls", (True, False), True,
           "Counter-rotating rolls and outlet removal past the gap (off for a screw conveyor alone)."),
    Effect("fem", "roll_friction", ("coulomb", "none"), "coulomb",
           "Regularised Coulomb friction between powder and rolls against the roll surface speed ω_R R."),
    Effect("fem", "seal_friction", ("coulomb", "none"), "coulomb",
           "Regularised Coulomb friction between powder and the fixed cheek plates (side seals)."),
    Effect("fem", "inlet", ("cg", "uniform"), "cg",
           "Inlet velocity: the phase-averaged CG field through the Keys transfer (thesis 3.4), or a uniform "
           "velocity with the same mean mass flow (a baseline that needs no DEM)."),
)


def by_stage(stage: str) -> dict[str, Effect]:
    return {e.name: e for e in EFFECTS if e.stage == stage}


def effects_markdown() -> str:
    """The registry as a Markdown table (docs/effects.md is generated from this)."""
    lines = ["| stage | effect | allowed | default | what it does |", "|---|---|---|---|---|"]
    for e in EFFECTS:
        allowed = ", ".join(f"`{str(c).lower()}`" for c in e.choices)
        lines.append(f"| {e.stage} | `{e.name}` | {allowed} | `{str(e.default).lower()}` | {e.doc} |")
    return "\n".join(lines) + "\n"
