"""Scene arguments of the CLI: files, samples, built-in spine and open-style houses."""

from __future__ import annotations

import pytest

from hsgm.cli.common import resolve_scene
from hsgm.errors import SceneError
from hsgm.scenes import builtin


def test_open_and_house_specs_pick_their_family(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(builtin, "builtin_open_house", lambda i: ("open", i))
    monkeypatch.setattr(builtin, "builtin_house", lambda i: ("spine", i))
    assert resolve_scene("open:3") == ("open", 3)  # type: ignore[comparison-overlap]
    assert resolve_scene("house:4") == ("spine", 4)  # type: ignore[comparison-overlap]


@pytest.mark.parametrize(("spec", "message"), [
    ("open:x", "'open:x': give a built-in house index, e.g. open:0"),
    ("open:99", "built-in open house index 99 is out of range; there are 20"),
    ("room.txt", "or open:<index>"),
])
def test_bad_specs_say_what_to_give(spec: str, message: str) -> None:
    with pytest.raises(SceneError, match=message.replace("(", r"\(").replace(")", r"\)")):
        resolve_scene(spec)
