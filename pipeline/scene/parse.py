"""Reading a scene: ``load_scene`` (YAML, a key given twice refused), ``parse_scene`` (validation and the
cross-field checks) and :class:`SceneError`, whose message names for each problem the key path, the value given
and what is allowed (with the field's unit)."""
from __future__ import annotations

from difflib import get_close_matches
from pathlib import Path
from typing import Any, Literal, get_args, get_origin

import yaml
from pydantic import BaseModel, ValidationError

from .device import B050HDevice, ConveyorDevice
from .model import Scene

__all__ = ["SceneError", "parse_scene", "load_scene", "resolved_yaml"]


class SceneError(ValueError):
    """A scene file is not valid; ``problems`` lists (key path, value, what is allowed)."""

    def __init__(self, source: str, problems: list[tuple[str, Any, str]]):
        self.source = source
        self.problems = problems
        lines = [f"{source}: {len(problems)} problem{'s' if len(problems) != 1 else ''} in the scene:"]
        for key, value, allowed in problems:
            shown = "(missing)" if value is _MISSING else repr(value)
            lines.append(f"  - {key}: got {shown}; {allowed}")
        super().__init__("\n".join(lines))


_MISSING = object()


def _wants_number(annotation) -> bool:
    """True if a field of this annotation takes a number (int, float or a Literal of numbers), not a bool."""
    if annotation is bool:
        return False
    if annotation in (int, float):
        return True
    args = get_args(annotation)
    if get_origin(annotation) is Literal:
        return any(isinstance(a, (int, float)) and not isinstance(a, bool) for a in args)
    return any(_wants_number(a) for a in args)


def _loc(loc: tuple) -> str:
    out = []
    for part in loc:
        if isinstance(part, int):
            out.append(f"[{part}]")
        elif part in ("b050h", "conveyor"):  # discriminated-union tag in pydantic's location
            continue
        else:
            out.append(("." if out else "") + str(part))
    return "".join(out) or "(top level)"


def _allowed(err: dict) -> str:
    t, ctx = err["type"], err.get("ctx") or {}
    if t == "extra_forbidden":
        return "unknown key (not in the schema; see docs/scenes.md)" + _did_you_mean(err["loc"])
    if t == "missing":
        return "required key is missing"
    if t == "finite_number":
        return "must be a finite number (not .nan or .inf)"
    if t in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        op = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<", "less_than_equal": "<="}[t]
        bound = next(iter(ctx.values()))
        return f"must be {op} {bound}"
    if t == "literal_error":
        return f"allowed: {ctx.get('expected')}"
    if t == "union_tag_invalid":
        return f"allowed kinds: {ctx.get('expected_tags')}"
    return err["msg"].replace("Value error, ", "")


def _submodel(annotation) -> type[BaseModel] | None:
    """The model class of a field annotation (``Model`` or ``Model | None``), or None."""
    for a in (annotation, *get_args(annotation)):
        if isinstance(a, type) and issubclass(a, BaseModel):
            return a
    return None


def _model_at(loc: tuple) -> type[BaseModel] | None:
    """The model whose fields are the keys at ``loc`` (a pydantic location, device tags included), or None."""
    model: Any = Scene
    for part in loc:
        if part in ("b050h", "conveyor"):
            model = B050HDevice if part == "b050h" else ConveyorDevice
            continue
        fields = getattr(model, "model_fields", None)
        if not fields or part not in fields:
            return None
        model = B050HDevice if (model is Scene and part == "device") else _submodel(fields[part].annotation)
    return model


def _all_keys(model=None, prefix: str = "") -> list[str]:
    """Every key path of the schema (the conveyor device's own keys under ``device.``)."""
    model = model or Scene
    out = []
    for name, fi in model.model_fields.items():
        key = prefix + name
        out.append(key)
        subs = (B050HDevice, ConveyorDevice) if (model is Scene and name == "device") else (_submodel(fi.annotation),)
        for sub in subs:
            if sub is not None:
                out += [k for k in _all_keys(sub, key + ".") if k not in out]
    return out


def _did_you_mean(loc: tuple) -> str:
    """'; did you mean ...?' for an unknown key: the nearest key of the same mapping (difflib), else the key paths
    elsewhere in the schema that end in the same name."""
    name = str(loc[-1])
    model = _model_at(loc[:-1])
    near = get_close_matches(name, list(model.model_fields), n=1, cutoff=0.6) if model is not None else []
    if near:
        where = _loc(loc[:-1])
        return f"; did you mean {(where + '.') if where != '(top level)' else ''}{near[0]}?"
    elsewhere = [k for k in _all_keys() if k.rsplit(".", 1)[-1] == name]
    return f"; did you mean {' or '.join(elsewhere[:3])}?" if elsewhere else ""


def _boolean_problems(data: Any, model: type[BaseModel], loc: tuple = ()) -> list[tuple[str, Any, str]]:
    """A YAML boolean (true/false) given where the schema takes a number (pydantic would read it as 1 or 0)."""
    out: list[tuple[str, Any, str]] = []
    if not isinstance(data, dict):
        return out
    for key, value in data.items():
        fi = model.model_fields.get(key) if isinstance(key, str) else None
        if fi is None:
            continue
        if model is Scene and key == "device":
            kind = value.get("kind", "b050h") if isinstance(value, dict) else None
            sub = {"b050h": B050HDevice, "conveyor": ConveyorDevice}.get(kind)
        else:
            sub = _submodel(fi.annotation)
        if sub is not None:
            out += _boolean_problems(value, sub, loc + (key,))
        elif isinstance(value, bool) and _wants_number(fi.annotation):
            unit = (fi.json_schema_extra or {}).get("unit", "")
            out.append((_loc(loc + (key,)), value, "a boolean (true/false) where a number is expected; give a "
                        "number" + (f" (unit: {unit})" if unit and unit != "-" else "")))
    return out


def _unit_of(loc: tuple) -> str:
    """Unit declared for the field at ``loc`` (walking the nested models), or ''."""
    fields = getattr(_model_at(tuple(loc[:-1])), "model_fields", None) if loc else None
    fi = fields.get(loc[-1]) if fields else None
    return (fi.json_schema_extra or {}).get("unit", "") if fi is not None else ""


def parse_scene(data: Any, source: str = "<scene>", text: str = "") -> Scene:
    """Validate an already-parsed mapping; raise :class:`SceneError` listing every problem.

    A ``device`` mapping without ``kind`` is the default device, ``b050h``."""
    if not isinstance(data, dict):
        raise SceneError(source, [("(top level)", type(data).__name__, "a scene file must be a YAML mapping")])
    if isinstance(data.get("device"), dict) and "kind" not in data["device"]:
        data = {**data, "device": {"kind": "b050h", **data["device"]}}
    booleans = _boolean_problems(data, Scene)
    try:
        scene = Scene.model_validate(data)
    except ValidationError as exc:
        problems = list(booleans)
        for err in exc.errors():
            if _loc(err["loc"]) in {key for key, _, _ in booleans}:
                continue    # the boolean read as 1 or 0 is out of range too: one message is enough
            unit = _unit_of(err["loc"])
            allowed = _allowed(err)
            if unit and unit != "-" and err["type"] not in ("extra_forbidden", "missing"):
                allowed += f" (unit: {unit})"
            value = _MISSING if err["type"] == "missing" else err.get("input")
            problems.append((_loc(err["loc"]), value, allowed))
        raise SceneError(source, problems) from None
    if booleans:
        raise SceneError(source, booleans)
    problems = scene.cross_field_problems()
    if problems:
        raise SceneError(source, problems)
    scene._source_text = text
    return scene


def _duplicate_keys(node, path: tuple = (), seen: set | None = None) -> list[tuple[str, Any, str]]:
    """Keys that appear more than once in one mapping of a composed YAML document (the last would win silently)."""
    seen = set() if seen is None else seen
    if id(node) in seen:
        return []
    seen.add(id(node))
    out: list[tuple[str, Any, str]] = []
    if isinstance(node, yaml.MappingNode):
        lines: dict[Any, list] = {}
        for k, v in node.value:
            if isinstance(k, yaml.ScalarNode) and k.tag != "tag:yaml.org,2002:merge":
                lines.setdefault(k.value, []).append((k.start_mark.line + 1, v))
        for name, hits in lines.items():
            if len(hits) > 1:
                values = [v.value if isinstance(v, yaml.ScalarNode) else "(mapping or list)" for _, v in hits]
                out.append((_loc(path + (name,)), values, "duplicate key (lines "
                             + ", ".join(str(n) for n, _ in hits) + "): each key may appear once in a mapping"))
        for k, v in node.value:
            out += _duplicate_keys(v, path + ((k.value if isinstance(k, yaml.ScalarNode) else "?"),), seen)
    elif isinstance(node, yaml.SequenceNode):
        for n, v in enumerate(node.value):
            out += _duplicate_keys(v, path + (n,), seen)
    return out


def _safe_load_unique(text: str, source: str) -> Any:
    """``yaml.safe_load`` (the same SafeLoader) that refuses a key given twice in one mapping."""
    loader = yaml.SafeLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        duplicates = _duplicate_keys(node)
        if duplicates:
            raise SceneError(source, duplicates)
        return loader.construct_document(node)
    finally:
        loader.dispose()


def load_scene(path) -> Scene:
    """Read a scene YAML file (``yaml.SafeLoader``; a key given twice in one mapping is an error) and validate it."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SceneError(str(path), [("(file)", str(path), "file not found")]) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SceneError(str(path), [("(file)", str(path), f"cannot read: {exc}")]) from None
    try:
        data = _safe_load_unique(text, str(path))
    except yaml.YAMLError as exc:
        raise SceneError(str(path), [("(yaml)", None, f"not valid YAML: {exc}")]) from None
    return parse_scene(data, str(path), text)


def resolved_yaml(scene: Scene) -> str:
    """The scene with all defaults filled in, as YAML."""
    return yaml.safe_dump(scene.model_dump(mode="json"), sort_keys=False, allow_unicode=True, width=100)
