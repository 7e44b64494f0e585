"""`--set PATH=VALUE` on trees of frozen dataclasses: conversion by declared type, one-line errors."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import pytest

from hsgm.config import apply_overrides, field_docs, parse_assignment, to_json, to_toml
from hsgm.errors import ConfigError


@dataclass(frozen=True)
class Switches:
    """Three switches."""

    geometric: bool = True
    semantic: bool = True
    decision: bool = True


@dataclass(frozen=True)
class Leaf:
    """Every kind of settable field."""

    size_m: float = 16.0  # side of the crop (m)
    count: int = 3
    """How many there are."""
    name: str = "a"
    mode: Literal["fast", "exact"] = "exact"  # the way it runs
    cap: int | None = None  # no cap when none
    where: Path | None = None
    images: tuple[str, ...] = ("front", "bev")
    band: tuple[float, float] = (0.3, 3.0)
    flag: bool = False
    channels: Switches = field(default_factory=Switches)

    def __post_init__(self) -> None:
        if self.count < 0:
            raise ConfigError(f"Leaf.count must be >= 0, got {self.count}")


@dataclass(frozen=True)
class Root:
    leaf: Leaf = field(default_factory=Leaf)
    depth: int = 1


def test_each_type_is_converted_from_text() -> None:
    tree = apply_overrides(Root(), [
        "leaf.size_m=12.5", "leaf.count=7", "leaf.name=b=c", "leaf.mode=fast", "leaf.cap=40", "leaf.where=/tmp/x",
        "leaf.images=front, left", "leaf.band=0.5,2", "leaf.flag=yes", "leaf.channels=geo,sem", "depth=2",
    ])
    leaf = tree.leaf
    assert (leaf.size_m, leaf.count, leaf.name, leaf.mode, leaf.cap) == (12.5, 7, "b=c", "fast", 40)
    assert leaf.where == Path("/tmp/x") and leaf.images == ("front", "left") and leaf.band == (0.5, 2.0)
    assert leaf.flag is True and leaf.channels == Switches(True, True, False) and tree.depth == 2
    back = apply_overrides(tree, ["leaf.cap=none", "leaf.channels=none", "leaf.images="])
    assert back.leaf.cap is None and back.leaf.channels == Switches(False, False, False) and back.leaf.images == ()


def test_the_original_tree_is_untouched() -> None:
    root = Root()
    apply_overrides(root, ["leaf.count=9"])
    assert root.leaf.count == 3


@pytest.mark.parametrize(("text", "message"), [
    ("leaf.nope=1", "--set leaf.nope: unknown field; 'leaf' has size_m, count"),
    ("nope=1", "--set nope: unknown field; 'the root' has leaf, depth"),
    ("leaf.count=2.5", "--set leaf.count=2.5: expected an integer"),
    ("leaf.size_m=wide", "--set leaf.size_m=wide: expected a number"),
    ("leaf.mode=slow", "--set leaf.mode=slow: choose one of fast, exact"),
    ("leaf.flag=maybe", "--set leaf.flag=maybe: expected true or false"),
    ("leaf.band=1", "--set leaf.band=1: expected 2 comma-separated values"),
    ("leaf.channels=x", "'x' names none or several of geometric, semantic, decision"),
    ("leaf=3", "--set leaf: is a group; set one of its fields: size_m"),
    ("depth.x=3", "--set depth.x: 'depth' is a value, not a group"),
    ("leaf.count=-1", "--set leaf.count=-1: Leaf.count must be >= 0, got -1"),
    ("leaf.count", "--set 'leaf.count': write PATH=VALUE"),
    ("=3", "write PATH=VALUE"),
])
def test_a_bad_assignment_is_one_line_naming_the_path(text: str, message: str) -> None:
    with pytest.raises(ConfigError) as err:
        apply_overrides(Root(), [text])
    assert message in str(err.value) and "\n" not in str(err.value)


def test_parse_assignment_splits_at_the_first_equals_sign() -> None:
    assert parse_assignment(" a.b = x=y ") == (("a", "b"), "x=y")


def test_doc_lines_come_from_trailing_comments_and_strings_under_fields() -> None:
    docs = field_docs(Leaf)
    assert docs["size_m"] == "side of the crop (m)" and docs["count"] == "How many there are."
    assert docs["mode"] == "the way it runs" and "name" not in docs


def test_toml_has_one_table_per_group_and_comments_none() -> None:
    text = to_toml(Root())
    assert "[leaf]\nsize_m = 16.0  # side of the crop (m)\ncount = 3  # How many there are." in text
    assert "# cap = none  # no cap when none" in text and "[leaf.channels]\ngeometric = true" in text
    assert 'images = ["front", "bev"]' in text and "depth = 1" in text


def test_json_is_strict_and_complete() -> None:
    import json

    data = json.loads(to_json(Root()))
    assert data["leaf"]["cap"] is None and data["leaf"]["band"] == [0.3, 3.0] and data["depth"] == 1
