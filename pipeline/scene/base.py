"""The base of every scene model: unknown keys, NaN and inf refused, defaults validated; and ``F``, a field with its
unit (SI) and meaning, which docs/scenes.md lists."""
from __future__ import annotations

from pydantic import BaseModel, ConfigDict, Field

__all__ = ["F", "Model"]


def F(default=..., *, unit: str = "-", doc: str, **constraints):
    """A documented field: ``unit`` and ``doc`` go into the schema (and docs/scenes.md)."""
    return Field(default, description=doc, json_schema_extra={"unit": unit}, **constraints)


class Model(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_default=True, str_strip_whitespace=True, allow_inf_nan=False)
