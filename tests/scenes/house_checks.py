"""Box checks shared by the house tests (spine and open style): parts by role, overlapping pairs."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Protocol

import numpy as np

from hsgm.scenes.house.parts import Part


class HasParts(Protocol):
    """A generated house with its box parts (world frame, m): `GeneratedHouse` or `OpenHouse`."""

    @property
    def parts(self) -> Iterable[Part]: ...


def boxes(h: HasParts, roles: set[str]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(lo, hi, instance id) arrays of the parts with one of `roles`."""
    parts = [p for p in h.parts if p.role in roles]
    return (np.array([p.lo for p in parts]), np.array([p.hi for p in parts]), np.array([p.instance for p in parts]))


def overlaps(alo: np.ndarray, ahi: np.ndarray, blo: np.ndarray, bhi: np.ndarray, tol: float = 1e-3) -> np.ndarray:
    """Pairs (i, j) whose boxes share a volume thicker than tol on every axis."""
    ov = np.minimum(ahi[:, None], bhi[None]) - np.maximum(alo[:, None], blo[None])
    return np.argwhere((ov > tol).all(axis=2))
