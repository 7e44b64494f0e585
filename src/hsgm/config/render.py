"""A tree of frozen dataclasses as plain data, TOML or JSON, with each field's doc line.

A field's doc line is the comment on its line in the class body
(`size_m: float = 16.0  # side of the crop (m)`) or the string literal right
under it (a docstring-style string); `field_docs` reads them from the source once per class.
"""

from __future__ import annotations

import ast
import dataclasses
import functools
import inspect
import io
import json
import math
import textwrap
import tokenize
import typing
from collections.abc import Callable, Hashable, Iterator, Mapping
from enum import Enum
from pathlib import Path
from typing import Any

Leaf = Any
KindOf = Callable[[Any], str | None]  # a group's kind name ("heuristic"), written as its `kind` key


def to_data(node: Any, kind_of: KindOf = lambda _: None) -> Any:
    """Nested dicts / lists of JSON types (None stays None); `kind_of` names a group's variant."""
    if dataclasses.is_dataclass(node) and not isinstance(node, type):
        out: dict[str, Any] = {}
        kind = kind_of(node)
        if kind is not None:
            out["kind"] = kind
        for f in dataclasses.fields(node):
            out[f.name] = to_data(getattr(node, f.name), kind_of)
        return out
    if isinstance(node, Mapping):
        return {str(k): to_data(v, kind_of) for k, v in node.items()}
    if isinstance(node, (tuple, list)):
        return [to_data(v, kind_of) for v in node]
    if isinstance(node, Path):
        return str(node)
    if isinstance(node, Enum):
        return node.value
    if isinstance(node, float) and not math.isfinite(node):
        return None
    return node


def to_json(node: Any, kind_of: KindOf = lambda _: None) -> str:
    """Strict JSON of the tree (no NaN), keys in field order."""
    return json.dumps(to_data(node, kind_of), indent=1, allow_nan=False)


def to_toml(node: Any, kind_of: KindOf = lambda _: None, docs: bool = True) -> str:
    """TOML of the tree, one table per group, each field followed by its doc line as a comment.

    TOML has no null: a field that is None is written as a comment (`# name = none`).
    """
    return "\n".join(_toml_lines(node, (), kind_of, docs)).strip() + "\n"


def field_docs(cls: type) -> dict[str, str]:
    """Field name -> its doc line (trailing comment, or the string literal under it), for a dataclass."""
    return _docs_of(cls)


@functools.cache
def _docs_of(cls: Hashable) -> dict[str, str]:
    try:
        source = textwrap.dedent(inspect.getsource(typing.cast(type, cls)))
    except (OSError, TypeError):
        return {}
    comments = _comments_by_line(source)
    body = ast.parse(source).body[0]
    if not isinstance(body, ast.ClassDef):
        return {}
    docs: dict[str, str] = {}
    for stmt, after in zip(body.body, [*body.body[1:], None], strict=True):
        if not (isinstance(stmt, ast.AnnAssign) and isinstance(stmt.target, ast.Name)):
            continue
        end = stmt.end_lineno or stmt.lineno
        text = " ".join(comments[n] for n in range(stmt.lineno, end + 1) if n in comments)
        if not text and isinstance(after, ast.Expr) and isinstance(after.value, ast.Constant):
            text = " ".join(str(after.value.value).split())
        if text:
            docs[stmt.target.id] = text
    return docs


def leaves(node: Any, prefix: tuple[str, ...] = ()) -> Iterator[tuple[tuple[str, ...], Leaf]]:
    """(path, value) of every non-group field under `node`, depth first in field order."""
    for f in dataclasses.fields(node):
        value = getattr(node, f.name)
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            yield from leaves(value, (*prefix, f.name))
        else:
            yield (*prefix, f.name), value


def _comments_by_line(source: str) -> dict[int, str]:
    out: dict[int, str] = {}
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type == tokenize.COMMENT:
            out[tok.start[0]] = tok.string.lstrip("#").strip()
    return out


def _toml_lines(node: Any, path: tuple[str, ...], kind_of: KindOf, docs: bool) -> list[str]:
    lines: list[str] = [f"[{'.'.join(path)}]"] if path else []
    field_doc = field_docs(type(node)) if docs else {}
    kind = kind_of(node)
    if kind is not None:
        lines.append(f'kind = "{kind}"')
    groups = []
    for f in dataclasses.fields(node):
        value = getattr(node, f.name)
        if dataclasses.is_dataclass(value) and not isinstance(value, type):
            groups.append((f.name, value))
            continue
        doc = f"  # {field_doc[f.name]}" if f.name in field_doc else ""
        if value is None:
            lines.append(f"# {f.name} = none{doc}")
        else:
            lines.append(f"{f.name} = {_toml_value(to_data(value, kind_of))}{doc}")
    for name, value in groups:
        lines.append("")
        lines.extend(_toml_lines(value, (*path, name), kind_of, docs))
    return lines


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {_toml_value(v)}" for k, v in value.items()) + "}"
    if value is None:
        return '"none"'
    return json.dumps(str(value))
