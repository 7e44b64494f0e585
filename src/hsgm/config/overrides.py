"""`--set a.b.c=value`: change one field deep in a tree of frozen dataclasses.

A path names fields from the root (`planner.history_length`, `agent.bev.size_m`).
The text is converted to the field's declared type: bool (true/false/yes/no/1/0),
int, float, str, a `Literal` (one of its values), `X | None` ('none' or 'null' for
None), `Path`, a tuple (comma-separated items), and a group of switches (a
dataclass of bools: the comma list of the switches that are on, by name or unique
prefix, or 'none'). The changed dataclass is rebuilt with `dataclasses.replace`,
so its own `__post_init__` checks the value; every error is one `ConfigError` line
naming the path and what it allows.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Literal, TypeVar, Union, get_args, get_origin

from hsgm.errors import ConfigError

T = TypeVar("T")
_TRUE = ("true", "yes", "on", "1")
_FALSE = ("false", "no", "off", "0")
_NONE = ("none", "null")


def apply_overrides(root: T, assignments: Sequence[str]) -> T:
    """`root` with each 'path=value' of `assignments` applied, in order."""
    for text in assignments:
        path, raw = parse_assignment(text)
        root = set_path(root, path, raw)
    return root


def parse_assignment(text: str) -> tuple[tuple[str, ...], str]:
    """'a.b=c' -> (('a', 'b'), 'c'); a malformed one is a `ConfigError`."""
    key, sep, value = text.partition("=")
    path = tuple(p.strip() for p in key.strip().split("."))
    if not sep or not all(path):
        raise ConfigError(f"--set {text!r}: write PATH=VALUE, e.g. --set planner.history_length=16")
    return path, value.strip()


def set_path(root: T, path: tuple[str, ...], raw: str) -> T:
    """`root` with the field at `path` set from the text `raw`."""
    return typing.cast(T, _set(root, path, raw, ()))


def replace_path(root: T, path: tuple[str, ...], value: Any) -> T:
    """`root` with the field at `path` replaced by `value` as it is (no conversion from text); the
    groups on the way are rebuilt, so their checks run and their errors pass through unchanged."""
    if not path:
        return typing.cast(T, value)
    node: Any = root
    head = path[0]
    if not dataclasses.is_dataclass(node) or isinstance(node, type) or head not in field_types(type(node)):
        raise ConfigError(f"no setting '{'.'.join(path)}' under {type(node).__name__}")
    return typing.cast(T, dataclasses.replace(node, **{head: replace_path(getattr(node, head), path[1:], value)}))


def field_types(cls: type) -> dict[str, Any]:
    """The resolved annotation of every dataclass field of `cls`."""
    hints = typing.get_type_hints(cls)
    return {f.name: hints[f.name] for f in dataclasses.fields(cls)}


def _set(node: Any, path: tuple[str, ...], raw: str, done: tuple[str, ...]) -> Any:
    where = ".".join((*done, path[0]))
    if not dataclasses.is_dataclass(node) or isinstance(node, type):
        raise ConfigError(f"--set {where}: '{'.'.join(done)}' is a value, not a group; it has no field '{path[0]}'")
    types_ = field_types(type(node))
    name = path[0]
    if name not in types_:
        raise ConfigError(f"--set {where}: unknown field; '{'.'.join(done) or 'the root'}' has {', '.join(types_)}")
    current = getattr(node, name)
    if len(path) > 1:
        value = _set(current, path[1:], raw, (*done, name))
    elif dataclasses.is_dataclass(current) and not _is_switches(type(current)):
        names = ", ".join(f.name for f in dataclasses.fields(current))
        raise ConfigError(f"--set {where}: is a group; set one of its fields: {names}")
    else:
        value = coerce(raw, types_[name], where, current)
    try:
        return dataclasses.replace(node, **{name: value})
    except ConfigError as exc:
        raise ConfigError(f"--set {where}={raw}: {exc}") from None
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"--set {where}={raw}: {exc}") from None


def coerce(raw: str, annotation: Any, where: str, current: Any = None) -> Any:
    """The text `raw` as a value of `annotation` (see the module docstring)."""
    origin, args = get_origin(annotation), get_args(annotation)
    if origin is Literal:
        return _literal(raw, args, where)
    if origin in (Union, types.UnionType):
        return _optional(raw, args, where, current)
    if origin is tuple:
        return _tuple(raw, args, where)
    if annotation is bool:
        return _bool(raw, where)
    if annotation in (int, float):
        return _number(raw, annotation, where)
    if annotation is str:
        return raw
    if annotation is Path:
        return Path(raw)
    if isinstance(annotation, type) and dataclasses.is_dataclass(annotation) and _is_switches(annotation):
        return _switches(raw, annotation, where)
    raise ConfigError(f"--set {where}: a field of type {_type_name(annotation)} cannot be set from the command line")


def _literal(raw: str, allowed: tuple[Any, ...], where: str) -> Any:
    for value in allowed:
        if str(value) == raw:
            return value
    raise ConfigError(f"--set {where}={raw}: choose one of {', '.join(map(str, allowed))}")


def _optional(raw: str, args: tuple[Any, ...], where: str, current: Any) -> Any:
    rest = [a for a in args if a is not type(None)]
    if type(None) in args and raw.lower() in _NONE:
        return None
    errors = []
    for candidate in rest:
        try:
            return coerce(raw, candidate, where, current)
        except ConfigError as exc:
            errors.append(str(exc))
    raise ConfigError(errors[0] if len(errors) == 1 else f"--set {where}={raw}: expected {_type_name(args)}")


def _tuple(raw: str, args: tuple[Any, ...], where: str) -> tuple[Any, ...]:
    items = [s.strip() for s in raw.split(",") if s.strip()] if raw.strip() else []
    if len(args) == 2 and args[1] is Ellipsis:
        return tuple(coerce(s, args[0], where) for s in items)
    if len(items) != len(args):
        raise ConfigError(f"--set {where}={raw}: expected {len(args)} comma-separated values")
    return tuple(coerce(s, a, where) for s, a in zip(items, args, strict=True))


def _bool(raw: str, where: str) -> bool:
    if raw.lower() in _TRUE:
        return True
    if raw.lower() in _FALSE:
        return False
    raise ConfigError(f"--set {where}={raw}: expected true or false")


def _number(raw: str, kind: type, where: str) -> Any:
    try:
        return kind(raw)
    except ValueError:
        raise ConfigError(f"--set {where}={raw}: expected {'an integer' if kind is int else 'a number'}") from None


def _is_switches(cls: type) -> bool:
    """A dataclass all of whose fields are bools: a group of on/off switches."""
    kinds = field_types(cls).values()
    return bool(kinds) and all(k is bool for k in kinds)


def _switches(raw: str, cls: type, where: str) -> Any:
    names = [f.name for f in dataclasses.fields(cls)]
    on: set[str] = set()
    for word in (w.strip() for w in raw.split(",") if w.strip()):
        if word.lower() in _NONE:
            continue
        hits = [n for n in names if n == word] or [n for n in names if n.startswith(word)]
        if len(hits) != 1:
            raise ConfigError(f"--set {where}={raw}: '{word}' names none or several of {', '.join(names)} "
                              "(give the switches that are on, comma-separated, or none)")
        on.add(hits[0])
    return cls(**{n: n in on for n in names})


def _type_name(annotation: Any) -> str:
    if isinstance(annotation, tuple):
        return " or ".join(_type_name(a) for a in annotation)
    return getattr(annotation, "__name__", str(annotation))
