"""docs/scenes.md's reference table: every scene key with its unit, default, allowed range and meaning."""
from __future__ import annotations

from typing import Literal

from pydantic import BaseModel

from .device import B050HDevice, ConveyorDevice
from .model import Scene

__all__ = ["scene_markdown"]


def scene_markdown() -> str:
    """Reference of every scene key (unit, default, allowed range, meaning) as Markdown (docs/scenes.md)."""
    rows = ["| key | unit | default | allowed | meaning |", "|---|---|---|---|---|"]

    def walk(model, prefix):
        for name, fi in model.model_fields.items():
            key = f"{prefix}{name}"
            ann = fi.annotation
            sub = None
            if isinstance(ann, type) and issubclass(ann, BaseModel):
                sub = ann
            if name == "device" and model is Scene:
                rows.append(f"| `device` | | `b050h` | kind: `b050h` or `conveyor` | {fi.description} |")
                walk(B050HDevice, "device.")
                walk(ConveyorDevice, "device[conveyor].")
                continue
            if sub is not None:
                walk(sub, key + ".")
                continue
            extra = fi.json_schema_extra or {}
            bounds = []
            for m in fi.metadata:
                for attr, op in (("gt", ">"), ("ge", "≥"), ("lt", "<"), ("le", "≤")):
                    v = getattr(m, attr, None)
                    if v is not None:
                        bounds.append(f"{op} {v}")
            if getattr(ann, "__origin__", None) is Literal or str(ann).startswith("typing.Literal"):
                bounds.append(" / ".join(f"`{a}`" for a in ann.__args__))
            default = "required" if fi.is_required() else (
                "(from factory)" if fi.default_factory is not None else f"`{fi.default}`")
            rows.append(f"| `{key}` | {extra.get('unit', '')} | {default} | {', '.join(bounds)} | "
                        f"{(fi.description or '').replace('|', '/')} |")

    walk(Scene, "")
    return "\n".join(rows) + "\n"
