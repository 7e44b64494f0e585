"""Drawing primitives of the visual prompts: colours, fonts, class markers, waypoint badges.

All coordinates are image pixels (u right, v down, continuous; pixel (u, v) has its
centre at (u + 0.5, v + 0.5)). Shared by the BEV (`hsgm.mapping.bev`) and the
front-view overlay (`hsgm.mapping.overlay`) so both show waypoints the same way.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from hsgm.scenes.categories import MPCAT40

RGB = tuple[int, int, int]
Font = ImageFont.FreeTypeFont | ImageFont.ImageFont
Box = tuple[float, float, float, float]

# Object marker colours: saturated, and none of them black, grey, red or the history blue,
# which the map and the decision channel use.
MARKER_COLORS: tuple[RGB, ...] = (
    (255, 127, 14),  # orange
    (44, 160, 44),  # green
    (148, 103, 189),  # purple
    (140, 86, 75),  # brown
    (227, 119, 194),  # pink
    (23, 190, 207),  # teal
    (188, 189, 34),  # olive
)
# Object marker shapes (no circle: circles are waypoints). 6 shapes x 7 colours give 42
# distinct (shape, colour) pairs, one for each of the 41 mpcat40 indices.
MARKER_SHAPES: tuple[str, ...] = ("square", "triangle", "diamond", "pentagon", "hexagon", "star")

TAG_PAD_PX = 3  # padding around tag text (P1..Pk, turn markers)


@dataclass(frozen=True)
class PromptStyle:
    """Colours (sRGB) and sizes (px) of the BEV and the front-view overlay."""

    unknown: RGB = (255, 255, 255)  # background: never observed
    navigable: RGB = (190, 190, 190)  # navigable floor (paper: grey)
    obstacle: RGB = (0, 0, 0)  # obstacles (paper: black)
    stairs: RGB = (236, 200, 120)  # stairs, a sand tint
    history: RGB = (30, 100, 230)  # agent arrow, trajectory and P1..Pk
    visited: RGB = (220, 30, 30)  # visited waypoints (paper: red)
    unvisited: RGB = (100, 100, 100)  # unvisited waypoints (paper: grey)
    ink: RGB = (0, 0, 0)  # label text
    halo: RGB = (255, 255, 255)  # outline around text and badges
    turn_marker: RGB = (20, 20, 20)  # L / R / B boxes of the front view
    label_font_px: int = 14  # object label text height
    marker_radius_px: int = 7  # object marker radius
    waypoint_radius_px: int = 13  # BEV waypoint circle radius
    waypoint_font_px: int = 16  # BEV waypoint id text height
    agent_length_px: int = 24  # BEV agent arrow length
    trajectory_width_px: int = 3  # BEV trajectory line width


@dataclass(frozen=True)
class Marker:
    """The class-specific marker of one object category."""

    shape: str
    color: RGB


def category_marker(label: str) -> Marker:
    """Deterministic (shape, colour) of a category; mpcat40 names get distinct pairs."""
    key = MPCAT40.index(label) if label in MPCAT40 else len(MPCAT40) + zlib.crc32(label.encode())
    return Marker(MARKER_SHAPES[key % len(MARKER_SHAPES)], MARKER_COLORS[key % len(MARKER_COLORS)])


@lru_cache(maxsize=32)
def font(size_px: int, bold: bool = True) -> Font:
    """A TrueType font of the given pixel size (DejaVu, else Pillow's bundled one); cached."""
    name = "DejaVuSans-Bold.ttf" if bold else "DejaVuSans.ttf"
    try:
        return ImageFont.truetype(name, size_px)
    except OSError:
        pass
    try:
        return ImageFont.load_default(size=size_px)  # Pillow >= 10.1 with FreeType
    except (TypeError, OSError):
        return ImageFont.load_default()


def shape_polygon(shape: str, u: float, v: float, r: float) -> list[tuple[float, float]]:
    """Vertices (px) of a marker shape of circumradius `r` centred at (u, v)."""
    if shape == "square":
        a = r * 0.8
        return [(u - a, v - a), (u + a, v - a), (u + a, v + a), (u - a, v + a)]
    n, phase, radii = {
        "triangle": (3, -np.pi / 2, (r,)),
        "diamond": (4, -np.pi / 2, (r,)),
        "pentagon": (5, -np.pi / 2, (r,)),
        "hexagon": (6, 0.0, (r,)),
        "star": (10, -np.pi / 2, (r * 1.15, r * 0.5)),
    }[shape]
    ang = phase + 2.0 * np.pi * np.arange(n) / n
    rad = np.resize(np.asarray(radii), n)
    return [(float(x), float(y)) for x, y in zip(u + rad * np.cos(ang), v + rad * np.sin(ang), strict=True)]


def draw_marker(draw: ImageDraw.ImageDraw, marker: Marker, u: float, v: float, r: float) -> None:
    """A filled class marker with a dark outline."""
    draw.polygon(shape_polygon(marker.shape, u, v, r), fill=marker.color, outline=(20, 20, 20), width=1)


def draw_badge(im: Image.Image, text: str, u: float, v: float, r: float, fill: RGB, style: PromptStyle) -> None:
    """A numbered circle (waypoint id) centred at (u, v): disc, white ring, white bold text."""
    disc, inner, size = _badge_masks(max(3, round(r)))
    x, y = round(u - size / 2.0), round(v - size / 2.0)
    im.paste(style.halo, (x, y), disc)
    im.paste(fill, (x, y), inner)
    digits = text_masks(text, _badge_font_px(text, r), 0)
    w, h = digits.size
    paste_text(im, digits, u - w / 2.0, v - h / 2.0, style.halo, None)


def _badge_font_px(text: str, r: float) -> int:
    return max(8, round(r * (1.25 if len(text) < 2 else 1.0)))


@lru_cache(maxsize=128)
def _badge_masks(r: int) -> tuple[Image.Image, Image.Image, int]:
    """Anti-aliased masks of a badge of radius r: the whole disc and its inside; cached."""
    size, ss = 2 * r + 2, 4  # canvas (px) and supersampling factor
    ring = max(1.0, r / 7.0)
    big = size * ss
    disc, inner = Image.new("L", (big, big), 0), Image.new("L", (big, big), 0)
    ImageDraw.Draw(disc).ellipse((ss, ss, big - ss, big - ss), fill=255)
    k = round((1 + ring) * ss)
    ImageDraw.Draw(inner).ellipse((k, k, big - k, big - k), fill=255)
    shrink = Image.Resampling.BOX
    return disc.resize((size, size), shrink), inner.resize((size, size), shrink), size


@dataclass(frozen=True)
class TextMasks:
    """Coverage masks ('L', 0-255) of one text on a tight canvas: the ink, and ink plus halo."""

    ink: Image.Image
    halo: Image.Image | None  # the ink grown by the halo width; None without a halo

    @property
    def size(self) -> tuple[int, int]:
        return self.ink.size


@lru_cache(maxsize=4096)
def text_masks(text: str, size_px: int, halo_px: int) -> TextMasks:
    """Rendered once per (text, size, halo) and reused every frame (font rendering is slow)."""
    f = font(size_px)
    probe = ImageDraw.Draw(Image.new("L", (1, 1)))
    x0, y0, x1, y1 = probe.textbbox((0, 0), text, font=f, stroke_width=halo_px)
    w, h = max(1, int(np.ceil(x1 - x0))), max(1, int(np.ceil(y1 - y0)))
    ink = Image.new("L", (w, h), 0)
    ImageDraw.Draw(ink).text((-x0, -y0), text, font=f, fill=255)
    if not halo_px:
        return TextMasks(ink, None)
    halo = Image.new("L", (w, h), 0)
    ImageDraw.Draw(halo).text((-x0, -y0), text, font=f, fill=255, stroke_width=halo_px, stroke_fill=255)
    return TextMasks(ink, halo)


def paste_text(im: Image.Image, masks: TextMasks, x: float, y: float, ink: RGB, halo: RGB | None) -> None:
    """Blend text with its top-left corner at (x, y) px (clipped at the image border)."""
    corner = (round(x), round(y))
    if masks.halo is not None and halo is not None:
        im.paste(halo, corner, masks.halo)
    im.paste(ink, corner, masks.ink)


def tag_box(text: str, u: float, v: float, size_px: int) -> Box:
    """The rectangle of a tag centred at (u, v) (see `draw_tag`)."""
    w, h = text_masks(text, size_px, 0).size
    pad = TAG_PAD_PX
    return (u - w / 2.0 - pad, v - h / 2.0 - pad, u + w / 2.0 + pad, v + h / 2.0 + pad)


def draw_tag(im: Image.Image, text: str, u: float, v: float, size_px: int, fill: RGB, ink: RGB) -> Box:
    """Text centred at (u, v) on a filled rectangle (P1..Pk, L / R / B); returns the rectangle."""
    box = tag_box(text, u, v, size_px)
    x0, y0, x1, y1 = (round(c) for c in box)
    im.paste(fill, (x0, y0, x1, y1))
    masks = text_masks(text, size_px, 0)
    w, h = masks.size
    paste_text(im, masks, u - w / 2.0, v - h / 2.0, ink, None)
    return box


def overlaps(a: Box, b: Box) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def halo_px(size_px: int) -> int:
    """Halo width of label text of a given size."""
    return max(1, size_px // 7)


# Label candidates beside a point: direction (du, dv) times the gap, and the fraction of the
# label's width / height that lies left of / above that point (right, left, up, down, diagonals).
_LABEL_SPOTS = (
    ((1.0, 0.0), (0.0, 0.5)),
    ((-1.0, 0.0), (1.0, 0.5)),
    ((0.0, -1.0), (0.5, 1.0)),
    ((0.0, 1.0), (0.5, 0.0)),
    ((0.7, -0.7), (0.0, 1.0)),
    ((0.7, 0.7), (0.0, 0.0)),
    ((-0.7, -0.7), (1.0, 1.0)),
    ((-0.7, 0.7), (1.0, 0.0)),
)


def place_label(
    text: str,
    u: float,
    v: float,
    gap: float,
    size_px: int,
    taken: list[Box],
    bounds: tuple[int, int],
) -> Box:
    """The box of a label beside (u, v) that stays in the image and avoids `taken`.

    Tries right, left, above, below, then the diagonals; falls back to the first
    in-image spot, then to the right side. Appends the chosen box to `taken`.
    """
    w, h = text_masks(text, size_px, halo_px(size_px)).size
    W, H = bounds
    best: Box | None = None
    for (du, dv), (fx, fy) in _LABEL_SPOTS:
        x0, y0 = u + du * gap - fx * w, v + dv * gap - fy * h
        box = (x0, y0, x0 + w, y0 + h)
        inside = x0 >= 0 and y0 >= 0 and x0 + w <= W and y0 + h <= H
        if inside and not any(overlaps(box, t) for t in taken):
            best = box
            break
        if inside and best is None:
            best = box
    if best is None:
        best = (u + gap, v - h / 2.0, u + gap + w, v + h / 2.0)
    taken.append(best)
    return best


def draw_label(im: Image.Image, text: str, box: Box, size_px: int, style: PromptStyle) -> None:
    """Label text in `style.ink` with a white halo (legible on any background) at `box`."""
    paste_text(im, text_masks(text, size_px, halo_px(size_px)), box[0], box[1], style.ink, style.halo)
