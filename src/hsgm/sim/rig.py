"""The camera rig on the agent: which views are rendered each step."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from hsgm.errors import ConfigError
from hsgm.types import CameraSpec


def _paper_cameras() -> tuple[CameraSpec, ...]:
    return (
        CameraSpec(name="front", yaw_deg=0.0),
        CameraSpec(name="left", yaw_deg=90.0),
        CameraSpec(name="right", yaw_deg=-90.0),
    )


@dataclass(frozen=True)
class CameraRig:
    """Cameras by name; the paper's rig is front / left / right (yaw 0, +90, -90 deg)."""

    cameras: tuple[CameraSpec, ...] = field(default_factory=_paper_cameras)

    def __post_init__(self) -> None:
        names = [c.name for c in self.cameras]
        if not names:
            raise ConfigError("a camera rig needs at least one camera")
        if len(set(names)) != len(names):
            raise ConfigError(f"camera names must be unique, got {names}")
        for c in self.cameras:
            if c.width <= 0 or c.height <= 0 or not 1.0 <= c.hfov_deg < 180.0:
                raise ConfigError(f"camera '{c.name}': bad size {c.width}x{c.height} or hfov {c.hfov_deg}")

    @staticmethod
    def paper(width: int = 640, height: int = 480, hfov_deg: float = 135.0, pitch_deg: float = -35.0,
              height_m: float = 1.2, with_back: bool = False) -> CameraRig:
        """The paper's three views (the authors' code adds a back view: `with_back`)."""
        cams = list(_paper_cameras()) + ([CameraSpec(name="back", yaw_deg=180.0)] if with_back else [])
        return CameraRig(tuple(replace(c, width=width, height=height, hfov_deg=hfov_deg, pitch_deg=pitch_deg,
                                       height_m=height_m) for c in cams))

    def camera(self, name: str) -> CameraSpec:
        for c in self.cameras:
            if c.name == name:
                return c
        raise ConfigError(f"no camera named '{name}' in the rig ({', '.join(c.name for c in self.cameras)})")
