"""Reading a ROS map_server / Nav2 map: the YAML, its image, the occupancy values.

The rules follow ``nav2_map_server/src/map_io.cpp`` (ros-navigation/navigation2):

* The YAML names ``image`` (relative to the YAML's folder unless absolute; ``~/`` is
  expanded), ``resolution`` (metres per pixel), ``origin`` ``[x, y, yaw]`` (the pose of
  the image's lower-left corner in the map frame), ``occupied_thresh``, ``free_thresh``,
  ``negate`` (0/1 or a boolean; default 0) and ``mode`` (``trinary``, the default,
  ``scale`` or ``raw``). Other keys are ignored, as map_server ignores them, except
  ``labels`` (this project's optional label image, beside the map image).
* A pixel's occupancy ``p`` is ``1 - grey / 255`` (``grey / 255`` when negated), in
  float32. ``trinary``: 100 where ``p >= occupied_thresh``, 0 where ``p <= free_thresh``
  (free wins when both hold), -1 (unknown) between. ``scale``: the values between
  become ``round(100 (p - free) / (occupied - free))``. Both: a pixel whose alpha is
  below 255 is unknown. ``raw``: the grey value itself, -1 outside ``[0, 100]``.
* A colour pixel's grey is the mean of its colour channels (ROS 1 map_server's rule);
  16-bit images are scaled to 8 bits.

What the robot may drive on follows Nav2's costmap static layer with its defaults
(``nav2_costmap_2d/plugins/static_layer.cpp``: ``lethal_threshold`` 100,
``trinary_costmap`` true): a value of 100 is a wall, -1 unknown, anything else floor.
Every problem is a :class:`MapFileError` whose text is one line naming the file.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from lsp_aig_mj.worlds.world import WorldGenerationError

MODES = ("trinary", "scale", "raw")
MAX_IMAGE_PIXELS = 200_000_000
"""Larger images are refused (PIL's decompression-bomb guard, raised from its default)."""
UNKNOWN, OCCUPIED_VALUE = -1, 100


class MapFileError(WorldGenerationError):
    """A map YAML or image that cannot be used; ``str()`` is the one line to show."""


@dataclass(frozen=True)
class MapMeta:
    """The fields of a map YAML, checked, with the image paths resolved."""

    yaml_path: Path
    image_path: Path
    resolution_m: float
    origin_xy_m: tuple[float, float]
    origin_yaw_rad: float
    occupied_thresh: float
    free_thresh: float
    negate: bool
    mode: str
    labels_path: Path | None = None


def _number(path: Path, doc: dict, key: str, default: float | None = None) -> float:
    if key not in doc:
        if default is None:
            raise MapFileError(f"{path}: {key}: missing (a map_server YAML needs it)")
        return default
    value = doc[key]
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise MapFileError(f"{path}: {key}: expected a number, got {value!r}")
    return float(value)


def _image_path(path: Path, doc: dict, key: str) -> Path:
    value = doc.get(key)
    if not isinstance(value, str) or not value.strip():
        raise MapFileError(f"{path}: {key}: expected the image's file name, got {value!r}")
    image = Path(value).expanduser()
    if not image.is_absolute():
        return path.parent / image
    if not image.is_file():
        beside = path.parent / image.name
        todo = f"write '{key}: {image.name}'"
        hint = f"; {beside} exists: {todo}" if beside.is_file() else f"; copy it beside, {todo}"
        raise MapFileError(f"{path}: {key}: no such file {image} (an absolute path{hint})")
    return image


def read_map_yaml(path: str | Path) -> MapMeta:
    """The checked fields of the map YAML at ``path``."""
    path = Path(path).expanduser()
    try:
        doc = yaml.safe_load(path.read_text())
    except OSError as err:
        raise MapFileError(f"{path}: cannot read the map YAML ({err.strerror})") from None
    except (UnicodeDecodeError, yaml.YAMLError):
        raise MapFileError(f"{path}: not a map YAML (malformed YAML or not text)") from None
    if not isinstance(doc, dict):
        raise MapFileError(f"{path}: not a map YAML (expected a mapping with image, resolution)")
    resolution = _number(path, doc, "resolution")
    if resolution <= 0:
        raise MapFileError(f"{path}: resolution: must be > 0 m per pixel, got {resolution}")
    origin = doc.get("origin")
    numbers = isinstance(origin, list) and all(
        isinstance(v, int | float) and not isinstance(v, bool) for v in origin
    )
    if not numbers or len(origin) != 3:
        raise MapFileError(f"{path}: origin: expected [x, y, yaw] (three numbers), got {origin!r}")
    occupied, free = _number(path, doc, "occupied_thresh"), _number(path, doc, "free_thresh")
    if not 0.0 <= free < occupied <= 1.0:
        raise MapFileError(f"{path}: free_thresh {free}, occupied_thresh {occupied}: "
                           "expected 0 <= free_thresh < occupied_thresh <= 1")
    negate = doc.get("negate", 0)
    if negate not in (0, 1):  # True and False compare equal to 1 and 0
        raise MapFileError(f"{path}: negate: expected 0 or 1, got {negate!r}")
    mode = doc.get("mode", "trinary")
    if mode not in MODES:
        raise MapFileError(f"{path}: mode: {mode!r} is not one of {', '.join(MODES)}")
    image = _image_path(path, doc, "image")
    labels = _image_path(path, doc, "labels") if doc.get("labels") is not None else None
    return MapMeta(path, image, resolution, (float(origin[0]), float(origin[1])),
                   float(origin[2]), occupied, free, bool(negate), mode, labels)


def read_image(path: Path, where: str = "") -> tuple[np.ndarray, np.ndarray | None, bool]:
    """``(pixels, alpha, colour)`` of an image file, top row first: ``pixels`` uint8,
    ``(h, w)`` or ``(h, w, 3)`` for colour; ``alpha`` uint8 ``(h, w)`` or None. ``where``
    (the YAML and key naming the file) starts the error lines."""
    from PIL import Image, UnidentifiedImageError

    if not path.is_file():
        raise MapFileError(f"{where}no such file {path}")
    Image.MAX_IMAGE_PIXELS = MAX_IMAGE_PIXELS
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            with Image.open(path) as im:
                im.load()
                return _pixels(im)
    except (UnidentifiedImageError, Image.DecompressionBombError, OSError, ValueError,
            SyntaxError):
        raise MapFileError(f"{where}{path} is not an image PIL can read (a map is a PGM or PNG)"
                           ) from None


def _pixels(im) -> tuple[np.ndarray, np.ndarray | None, bool]:
    if im.mode in ("I;16", "I;16B", "I;16L", "I"):
        return (np.asarray(im, dtype=np.uint32) >> 8).clip(0, 255).astype(np.uint8), None, False
    if im.mode == "P" or im.mode not in ("1", "L", "LA", "RGB", "RGBA"):
        im = im.convert("RGBA")
    a = np.asarray(im)
    if im.mode == "1":
        return a.astype(np.uint8) * 255, None, False
    if im.mode == "L":
        return a, None, False
    if im.mode == "LA":
        return a[..., 0], a[..., 1], False
    return a[..., :3], (a[..., 3] if im.mode == "RGBA" else None), True


def grey_of(pixels: np.ndarray) -> np.ndarray:
    """8-bit grey of ``pixels``: colour channels averaged (integer mean, as ROS 1)."""
    if pixels.ndim == 3:
        return (pixels.astype(np.uint16).sum(axis=2) // 3).astype(np.uint8)
    return pixels


def occupancy_values(grey: np.ndarray, alpha: np.ndarray | None, meta: MapMeta) -> np.ndarray:
    """map_server's OccupancyGrid values (int8: -1, 0..100) per pixel, top row first."""
    if meta.mode == "raw":
        values = grey.astype(np.int16)
        return np.where(values > OCCUPIED_VALUE, UNKNOWN, values).astype(np.int8)
    norm = grey.astype(np.float32) / np.float32(255.0)
    p = norm if meta.negate else np.float32(1.0) - norm
    occ_t, free_t = np.float32(meta.occupied_thresh), np.float32(meta.free_thresh)
    values = np.full(grey.shape, UNKNOWN, dtype=np.int8)
    values[p >= occ_t] = OCCUPIED_VALUE
    values[p <= free_t] = 0
    if meta.mode == "scale":
        between = (p > free_t) & (p < occ_t)
        scaled = np.round((p - free_t) / (occ_t - free_t) * np.float32(100.0))
        values[between] = scaled[between].astype(np.int8)
    if alpha is not None:
        values[alpha < 255] = UNKNOWN
    return values


@dataclass(frozen=True)
class MapPixels:
    """A map read from disk, rows flipped so that row 0 is the image's bottom (y up)."""

    meta: MapMeta
    values: np.ndarray
    """OccupancyGrid values per pixel (int8), row 0 at the origin's y."""
    labels: np.ndarray | None
    """Class per pixel from the label image (uint8, :mod:`lsp_aig_mj.grid` codes) or None."""


def label_classes(pixels: np.ndarray) -> np.ndarray:
    """Label image colours -> classes: red-dominant pixels RED, blue-dominant BLUE, the
    rest HALLWAY (a channel > 127 with the other two <= 127 dominates)."""
    from lsp_aig_mj.grid import BLUE, HALLWAY, RED

    if pixels.ndim == 2:
        return np.full(pixels.shape, HALLWAY, dtype=np.uint8)
    hi = pixels > 127
    red = hi[..., 0] & ~hi[..., 1] & ~hi[..., 2]
    blue = hi[..., 2] & ~hi[..., 0] & ~hi[..., 1]
    return np.select([red, blue], [RED, BLUE], HALLWAY).astype(np.uint8)


def read_map(path: str | Path) -> MapPixels:
    """The map YAML at ``path`` and its image(s) as per-pixel values (y up)."""
    meta = read_map_yaml(path)
    pixels, alpha, _ = read_image(meta.image_path, f"{meta.yaml_path}: image: ")
    if min(pixels.shape[:2]) < 2:
        raise MapFileError(f"{meta.yaml_path}: image: {meta.image_path} has "
                           f"{pixels.shape[1]}x{pixels.shape[0]} pixels: not a map")
    values = occupancy_values(grey_of(pixels), alpha, meta)[::-1]
    labels = None
    if meta.labels_path is not None:
        lab, _, _ = read_image(meta.labels_path, f"{meta.yaml_path}: labels: ")
        if lab.shape[:2] != pixels.shape[:2]:
            raise MapFileError(
                f"{meta.yaml_path}: labels: {lab.shape[1]}x{lab.shape[0]} pixels, but the map "
                f"image is {pixels.shape[1]}x{pixels.shape[0]}; draw it at the map's size"
            )
        labels = label_classes(lab)[::-1]
    return MapPixels(meta, np.ascontiguousarray(values), labels)
