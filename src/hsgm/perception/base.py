"""The one interface every segmenter implements."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from hsgm.types import InstanceMask, View


@runtime_checkable
class Segmenter(Protocol):
    """Finds object instances in one camera view."""

    def segment(self, view: View) -> list[InstanceMask]:
        """Instances visible in `view`; each mask is H x W bool at the view's resolution."""
        ...
