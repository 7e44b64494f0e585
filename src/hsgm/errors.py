"""The one exception hierarchy of hsgm.

Every message says what was wrong, where (file, episode id, field) and what to do.
The CLI turns any `HsgmError` into one line on stderr and exit status 2.
"""

from __future__ import annotations


class HsgmError(Exception):
    """Base class of every error a user can cause."""


class ConfigError(HsgmError):
    """A setting is out of range or inconsistent."""


class SceneError(HsgmError):
    """A scene file is missing, corrupt, or unusable (e.g. it has no floor)."""


class NavMeshError(HsgmError):
    """The navigation mesh could not be built, loaded or queried."""


class SimulatorError(HsgmError):
    """The simulator was asked something impossible (unknown action, bad pose)."""


class DatasetError(HsgmError):
    """An episode file is malformed: names the file, the episode id and the field."""


class PerceptionError(HsgmError):
    """A segmenter could not run (missing weights, bad image)."""


class PlannerError(HsgmError):
    """A planner failed for good (after retries and fallbacks)."""


class MissingDependencyError(HsgmError):
    """An optional dependency is not installed; the message names the extra."""

    def __init__(self, module: str, extra: str, purpose: str) -> None:
        super().__init__(
            f"{purpose} needs the Python package '{module}', which is not installed: "
            f"run `pip install 'hsgm[{extra}]'` (or `.venv/bin/pip install -e '.[{extra}]'`)."
        )
        self.module = module
        self.extra = extra


def require(module: str, extra: str, purpose: str) -> object:
    """Import an optional dependency lazily, or raise `MissingDependencyError`."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise MissingDependencyError(module, extra, purpose) from exc
