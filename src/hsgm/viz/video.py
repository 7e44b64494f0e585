"""The episode video: the record's front-view frames as MP4 (imageio-ffmpeg) or GIF (Pillow)."""

from __future__ import annotations

import importlib.util
import logging
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
from PIL import Image

from hsgm.errors import ConfigError

_log = logging.getLogger("hsgm")
FORMATS = ("auto", "mp4", "gif")


@dataclass(frozen=True)
class VideoConfig:
    """How episode videos are written."""

    format: str = "auto"  # "mp4" (needs imageio-ffmpeg), "gif", or "auto": mp4 when available, else gif
    fps: float = 8.0  # frames per second (one frame per agent step)
    max_width_px: int = 640  # frames wider than this are scaled down
    max_frames: int = 600  # longer episodes are subsampled evenly

    def validate(self) -> None:
        if self.format not in FORMATS:
            raise ConfigError(f"video format '{self.format}': choose one of {', '.join(FORMATS)}")
        if not self.fps > 0 or self.max_width_px < 16 or self.max_frames < 1:
            raise ConfigError(f"video settings {self}: fps must be > 0, max_width_px >= 16, max_frames >= 1")


@dataclass(frozen=True)
class VideoResult:
    """The written video (None when there was nothing to write) and a note for the page."""

    path: Path | None
    frames: int
    note: str | None
    poster: Path | None = None  # the first frame (shown before the video plays)


def mp4_available() -> bool:
    """True when imageio-ffmpeg (the MP4 writer) is installed."""
    return importlib.util.find_spec("imageio_ffmpeg") is not None


def _frame_paths(run_dir: Path, frames: Sequence[object], max_frames: int) -> tuple[list[Path], int]:
    """Existing frame files (subsampled to `max_frames`) and how many listed ones are missing."""
    listed = [run_dir / f for f in frames if isinstance(f, str) and f]
    present = [p for p in listed if p.is_file()]
    if len(present) > max_frames:
        keep = np.linspace(0, len(present) - 1, max_frames).round().astype(int)
        present = [present[k] for k in keep]
    return present, len(listed) - sum(p.is_file() for p in listed)


def _load_frames(paths: Sequence[Path], max_width: int) -> list[npt.NDArray[np.uint8]]:
    """RGB frames, all at the first readable frame's size scaled to `max_width` and rounded to even."""
    out: list[npt.NDArray[np.uint8]] = []
    size: tuple[int, int] | None = None
    for path in paths:
        try:
            with Image.open(path) as im:
                rgb = im.convert("RGB")
        except OSError as exc:
            _log.warning("video: skipping unreadable frame %s (%s)", path, exc)
            continue
        if size is None:
            scale = min(1.0, max_width / rgb.width)
            size = (max(2, round(rgb.width * scale) // 2 * 2), max(2, round(rgb.height * scale) // 2 * 2))
        if rgb.size != size:
            rgb = rgb.resize(size, Image.Resampling.BILINEAR)
        out.append(np.asarray(rgb))
    return out


def write_video(run_dir: Path, frames: Sequence[object], out_stem: Path, config: VideoConfig = VideoConfig()) -> VideoResult:
    """Write `<out_stem>.mp4` or `.gif` from frame paths relative to `run_dir`."""
    config.validate()
    paths, missing = _frame_paths(Path(run_dir), frames, config.max_frames)
    images = _load_frames(paths, config.max_width_px)
    lost = f"; {missing} of the listed frame files {'is' if missing == 1 else 'are'} missing" if missing else ""
    if not images:
        return VideoResult(None, 0, f"no video: the record has no readable frames{lost}")
    fmt = "mp4" if config.format == "mp4" or (config.format == "auto" and mp4_available()) else "gif"
    out_stem.parent.mkdir(parents=True, exist_ok=True)
    path = out_stem.with_name(f"{out_stem.name}.{fmt}")
    if fmt == "mp4":
        _write_mp4(path, images, config.fps)
    else:
        _write_gif(path, images, config.fps)
    return VideoResult(path, len(images), lost.lstrip("; ") or None, paths[0])


def _write_mp4(path: Path, images: Sequence[npt.NDArray[np.uint8]], fps: float) -> None:
    from hsgm.errors import require

    ffmpeg = require("imageio_ffmpeg", "viz", "MP4 episode videos")
    h, w = images[0].shape[:2]
    writer = ffmpeg.write_frames(  # type: ignore[attr-defined]
        str(path), (w, h), fps=fps, codec="libx264", pix_fmt_out="yuv420p", quality=5,
        macro_block_size=2, output_params=["-movflags", "+faststart"])
    writer.send(None)
    for image in images:
        writer.send(np.ascontiguousarray(image))
    writer.close()


def _write_gif(path: Path, images: Sequence[npt.NDArray[np.uint8]], fps: float) -> None:
    frames = [Image.fromarray(im).quantize(colors=128, method=Image.Quantize.MEDIANCUT) for im in images]
    frames[0].save(path, save_all=True, append_images=frames[1:], duration=round(1000.0 / fps), loop=0, optimize=True)
