"""Readers of real map files: Moving AI grids and scenarios, ROS map_server maps.

Every reader returns a :class:`~.world.Raster` in world coordinates (row 0 of
the raster is the bottom) and raises :class:`pathbench.ValidationError`
naming the file (and line or field) when the file is malformed.

Moving AI ``.map`` (octile grids, one world unit per cell)
    ``type octile`` / ``height H`` / ``width W`` / ``map`` and exactly H rows
    of W characters (blank lines after the last row are ignored; any other
    line beyond the H-th row is an error). ``.``, ``G`` and ``S`` (swamp) are
    passable; ``@``, ``O``, ``T`` (trees) and ``W`` (water) are blocked.
    Axis convention: file row 0 is the TOP of the map, so the cell in file
    row i, column j is the unit square ``[j, j + 1] x [H - 1 - i, H - i]``;
    its centre is ``(j + 0.5, H - i - 0.5)``. The map covers ``[0, W] x [0, H]``.

Moving AI ``.scen`` (scenario files)
    ``version 1`` and lines of 9 tab-separated fields (bucket, map, width,
    height, start x, start y, goal x, goal y, optimal length), x being the
    column and y the file row; the optimal length is a finite number >= 0,
    and the width and height are at most :data:`MAX_CELLS` and those of the
    map (of a ``.map``'s header). ``pair = K`` picks the K-th line after the
    header, counting from 0; start and goal are the centres of their cells.
    The map is the file of that name beside the ``.scen`` file.

ROS map_server ``.yaml`` + PGM
    ``image``, ``resolution`` (world units per cell), ``origin`` ``[x, y,
    yaw]`` (the lower-left corner of the image's bottom-left pixel; yaw must
    be 0), ``negate``, ``occupied_thresh``, ``free_thresh``, optional
    ``mode`` (``trinary``, the default, or ``scale``; both classify cells
    the same way). With ``p = (maxval - v) / maxval`` (``v / maxval`` when
    negate is 1) a cell is occupied if ``p > occupied_thresh``, free if
    ``p < free_thresh`` and unknown otherwise; unknown cells are blocked
    unless ``unknown = "free"``. The image is a binary (P5) or plain (P2)
    PGM; image row 0 is the top. The YAML is read as the flat ``key: value``
    lines map_server writes (no YAML library needed). Every number is finite;
    a plain PGM's pixels are integers in ``0 .. maxval``. The numbers of the
    map's geometry are bounded so that the model's arithmetic on them stays
    exact enough: ``resolution`` is at least :data:`MIN_RESOLUTION`, the map
    ``[x0, x0 + W res] x [y0, y0 + H res]`` lies within
    ``+-``:data:`MAX_COORDINATE`, and a cell's side is at least
    :data:`MIN_RELATIVE_RESOLUTION` times the largest magnitude of those
    coordinates (so rounding a coordinate moves it by far less than the
    model's tolerance of 1e-9 of a cell).

Maps larger than :data:`MAX_CELLS` cells on a side are refused before any
grid is allocated.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pathbench.errors import ValidationError, check_known_keys

from .world import Raster

__all__ = [
    "MAP_SUFFIXES",
    "MAX_CELLS",
    "MAX_COORDINATE",
    "MIN_RELATIVE_RESOLUTION",
    "MIN_RESOLUTION",
    "MapPair",
    "read_map",
    "read_movingai_map",
    "read_ros_map",
    "read_scen_pair",
    "scen_pair_count",
]

MAX_CELLS = 4096
# A map_server map's geometry (world units). The world's tolerance is 1e-9 of its size (1e-9
# for worlds smaller than 1) and 1e-9 of a cell on a raster. A cell of at least MIN_RESOLUTION
# is a thousand of those tolerances wide; coordinates within MAX_COORDINATE keep squared
# distances below 1e19; with a cell of at least MIN_RELATIVE_RESOLUTION times the largest
# coordinate M, rounding a coordinate (1.1e-16 M at most) moves it by at most 1.1e-10 of a
# cell, a ninth of the tolerance.
MIN_RESOLUTION = 1e-6
MAX_COORDINATE = 1e9
MIN_RELATIVE_RESOLUTION = 1e-6
# Digits of a plain PGM pixel read at once (int64 holds 18): a longer one exceeds any maxval.
PIXEL_DIGITS = 18
PGM_SPACE = b" \t\n\r\v\f"
IS_PGM_SPACE = np.isin(np.arange(256), np.frombuffer(PGM_SPACE, dtype=np.uint8))
# A byte that is neither a digit nor PGM whitespace; a run of digits too long for a pixel.
NOT_A_DIGIT = re.compile(rb"[^0-9 \t\n\r\v\f]")
TOO_LONG = re.compile(rb"[0-9]{%d}" % (PIXEL_DIGITS + 1))
MAP_SUFFIXES = (".map", ".yaml", ".yml")
PASSABLE = frozenset(".GS")
BLOCKED = frozenset("@OTW")
ROS_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode")
UNKNOWN = ("blocked", "free")


def _read_text(path: Path) -> str:
    try:
        return path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ValidationError(f"{path}: cannot be read: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise ValidationError(f"{path.name}: is not a text file") from None


def _shown(value) -> str:
    """``value`` for a message, cut to 40 characters."""
    text = value.decode("ascii", "replace") if isinstance(value, bytes) else str(value)
    return text if len(text) <= 40 else f"{text[:37]}..."


def _check_size(path: Path, width: int, height: int) -> None:
    if width < 1 or height < 1:
        raise ValidationError(
            f"{path.name}: map size must be at least 1 x 1, got {_shown(width)} x {_shown(height)}"
        )
    if width > MAX_CELLS or height > MAX_CELLS:
        raise ValidationError(
            f"{path.name}: map of {_shown(width)} x {_shown(height)} cells exceeds the limit of "
            f"{MAX_CELLS} x {MAX_CELLS} cells"
        )


# -- Moving AI ----------------------------------------------------------------------


def _movingai_header(path: Path, lines: list[str]) -> tuple[int, int, int]:
    """The index of a ``.map`` file's ``map`` line, and the width and height its header gives."""
    header = {}
    i = 0
    while i < len(lines) and lines[i].strip() != "map":
        parts = lines[i].split()
        if len(parts) == 2:
            header[parts[0].lower()] = parts[1]
        elif lines[i].strip():
            raise ValidationError(
                f"{path.name}: line {i + 1}: expected 'key value' or 'map', got {lines[i][:40]!r}"
            )
        i += 1
    if i == len(lines):
        raise ValidationError(f"{path.name}: no 'map' line: not a Moving AI map")
    if header.get("type", "octile") != "octile":
        raise ValidationError(
            f"{path.name}: type {header['type']!r} is not supported (only 'octile' grids)"
        )
    try:
        height, width = int(header["height"]), int(header["width"])
    except KeyError as exc:
        raise ValidationError(f"{path.name}: header has no {exc.args[0]!r} line") from None
    except ValueError:
        raise ValidationError(f"{path.name}: height and width must be integers") from None
    _check_size(path, width, height)
    return i, width, height


def read_movingai_map(path) -> Raster:
    """The raster of a Moving AI ``.map`` file (one world unit per cell, origin (0, 0))."""
    path = Path(path)
    lines = _read_text(path).splitlines()
    i, width, height = _movingai_header(path, lines)
    body = lines[i + 1 :]
    while body and not body[-1].strip():
        body.pop()  # blank lines at the end of the file
    if len(body) < height:
        raise ValidationError(f"{path.name}: {len(body)} map rows, the header says {height}")
    if len(body) > height:
        raise ValidationError(
            f"{path.name}: line {i + 2 + height}: a map row beyond the header's height "
            f"{height} (the file has {len(body)} rows after 'map')"
        )
    rows = body
    reasons = []
    for r, row in enumerate(rows):
        if len(row) != width:
            reasons.append(
                f"{path.name}: line {i + 2 + r}: {len(row)} cells, the header says width {width}"
            )
        else:
            bad = set(row) - PASSABLE - BLOCKED
            if bad:
                col = min(row.index(ch) for ch in bad)
                reasons.append(
                    f"{path.name}: line {i + 2 + r}, column {col}: unknown terrain "
                    f"{row[col]!r} (passable: . G S; blocked: @ O T W)"
                )
        if len(reasons) >= 10:
            break
    if reasons:
        raise ValidationError(reasons)
    chars = np.frombuffer("".join(rows).encode("ascii"), dtype=np.uint8).reshape(height, width)
    blocked = np.isin(chars, np.frombuffer("".join(sorted(BLOCKED)).encode(), dtype=np.uint8))
    return Raster(blocked[::-1], origin=(0.0, 0.0), resolution=1.0)


@dataclass(frozen=True)
class MapPair:
    """One line of a ``.scen`` file: the map, start and goal (world coordinates), octile optimum."""

    map_path: Path
    index: int
    start: tuple[float, float]
    goal: tuple[float, float]
    optimal_length: float


def _scen_lines(path: Path) -> list[str]:
    lines = [ln for ln in _read_text(path).splitlines() if ln.strip()]
    if not lines or not lines[0].lower().startswith("version"):
        raise ValidationError(f"{path.name}: first line must be 'version 1' (a Moving AI scenario)")
    return lines[1:]


def scen_pair_count(path) -> int:
    """The number of start/goal pairs in a ``.scen`` file."""
    return len(_scen_lines(Path(path)))


def scen_map_files(path) -> list[Path]:
    """The maps a ``.scen`` file names (each once, in order), as looked for beside it."""
    path = Path(path)
    names: dict[str, None] = {}
    for line in _scen_lines(path):
        fields = line.split("\t")
        if len(fields) == 9:
            names.setdefault(Path(fields[1]).name)
    return [path.parent / name for name in names]


def read_scen_pair(path, pair: int) -> MapPair:
    """The ``pair``-th start/goal (0-based) of a ``.scen`` file, with its map beside it."""
    path = Path(path)
    lines = _scen_lines(path)
    if isinstance(pair, bool) or not isinstance(pair, int):
        raise ValidationError(f"{path.name}: pair must be an integer, got {pair!r}")
    if not 0 <= pair < len(lines):
        raise ValidationError(
            f"{path.name}: pair {pair} does not exist: the file has "
            f"{len(lines)} pairs, 0 .. {len(lines) - 1}"
        )
    fields = lines[pair].split("\t")
    where = f"{path.name}: line {pair + 2}"
    if len(fields) != 9:
        raise ValidationError(f"{where}: expected 9 tab-separated fields, got {len(fields)}")
    try:
        width, height, sx, sy, gx, gy = (int(f) for f in fields[2:8])
    except ValueError:
        raise ValidationError(f"{where}: width, height and coordinates must be integers") from None
    try:
        optimal = float(fields[8])
    except ValueError:
        optimal = math.nan
    if not (math.isfinite(optimal) and optimal >= 0):
        raise ValidationError(
            f"{where}: optimal length must be a finite number >= 0, got {fields[8][:40]!r}"
        )
    if not (1 <= width <= MAX_CELLS and 1 <= height <= MAX_CELLS):
        raise ValidationError(
            f"{where}: map size {_shown(width)} x {_shown(height)} must be 1 .. {MAX_CELLS} "
            "cells a side"
        )
    map_path = path.parent / Path(fields[1]).name
    if not map_path.is_file():
        raise ValidationError(
            f"{where}: its map {fields[1]!r} is not beside it (looked for {map_path})"
        )
    if map_path.suffix.lower() == ".map":
        _, map_width, map_height = _movingai_header(map_path, _read_text(map_path).splitlines())
        if (map_width, map_height) != (width, height):
            raise ValidationError(
                f"{where}: gives a {width} x {height} map (width x height), but "
                f"{map_path.name} is {map_width} x {map_height}: the pair is not on this map"
            )
    for name, (x, y) in (("start", (sx, sy)), ("goal", (gx, gy))):
        if not (0 <= x < width and 0 <= y < height):
            raise ValidationError(
                f"{where}: {name} ({x}, {y}) is outside the {width} x {height} map"
            )
    return MapPair(
        map_path=map_path,
        index=pair,
        start=(sx + 0.5, height - sy - 0.5),
        goal=(gx + 0.5, height - gy - 0.5),
        optimal_length=optimal,
    )


# -- ROS map_server ------------------------------------------------------------------


def _yaml_value(text: str):
    text = text.strip()
    if len(text) >= 2 and text[0] == text[-1] and text[0] in "'\"":
        return text[1:-1]
    if text.startswith("[") and text.endswith("]"):
        return [_yaml_value(t) for t in text[1:-1].split(",") if t.strip()]
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def _read_flat_yaml(path: Path) -> dict:
    data = {}
    for n, line in enumerate(_read_text(path).splitlines(), start=1):
        body = line.split("#", 1)[0].rstrip()
        if not body.strip():
            continue
        if ":" not in body or body.startswith((" ", "\t", "-")):
            raise ValidationError(
                f"{path.name}: line {n}: expected 'key: value', got {line[:40]!r}"
            )
        key, value = body.split(":", 1)
        data[key.strip()] = _yaml_value(value)
    return data


def map_image_file(path) -> Path | None:
    """The image a map_server YAML file names (beside it or relative to it), or None."""
    path = Path(path)
    image = _read_flat_yaml(path).get("image")
    if not isinstance(image, str) or not image:
        return None
    return path.parent / image


def read_pgm(path) -> tuple[np.ndarray, int]:
    """The pixels ``(height, width)`` (image row 0 at the top) and maxval of a P5 or P2 PGM."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ValidationError(f"{path}: cannot be read: {exc.strerror or exc}") from None
    magic = raw[:2]
    if magic not in (b"P5", b"P2"):
        raise ValidationError(
            f"{path.name}: not a PGM image (starts with {raw[:2]!r}; only P5 and P2 are read)"
        )
    # Header: magic, width, height, maxval, separated by whitespace and comments.
    tokens: list[bytes] = []
    pos = 2
    while len(tokens) < 3:
        while pos < len(raw) and raw[pos : pos + 1].isspace():
            pos += 1
        if raw[pos : pos + 1] == b"#":
            pos = raw.find(b"\n", pos) + 1 or len(raw)
            continue
        start = pos
        while pos < len(raw) and not raw[pos : pos + 1].isspace() and raw[pos : pos + 1] != b"#":
            pos += 1
        if start == pos:
            raise ValidationError(f"{path.name}: PGM header ends early")
        tokens.append(raw[start:pos])
    try:
        width, height, maxval = (int(t) for t in tokens)
    except ValueError:
        raise ValidationError(
            f"{path.name}: PGM header must give integer width, height and maxval"
        ) from None
    _check_size(path, width, height)
    if not 0 < maxval < 65536:
        raise ValidationError(f"{path.name}: PGM maxval must be in 1 .. 65535, got {maxval}")
    if magic == b"P5":
        pos += 1  # exactly one whitespace byte before the pixels
        dtype = np.dtype(">u2") if maxval > 255 else np.dtype(np.uint8)
        need = width * height * dtype.itemsize
        if len(raw) - pos < need:
            raise ValidationError(
                f"{path.name}: {len(raw) - pos} bytes of pixels, {width} x {height} needs {need}"
            )
        pixels = np.frombuffer(raw, dtype=dtype, count=width * height, offset=pos)
    else:
        body = raw[pos:]
        if b"#" in body:
            body = re.sub(rb"#[^\r\n]*", b"", body)  # a comment runs to the end of its line
        pixels = _plain_pixels(path, body, width, height, maxval)
    pixels = pixels.reshape(height, width).astype(np.int64, copy=False)
    over = np.flatnonzero(pixels > maxval)
    if over.size:
        k = int(over[0])
        raise ValidationError(
            f"{path.name}: pixel at image row {k // width}, column {k % width}: "
            f"{pixels.flat[k]} exceeds maxval {maxval}"
        )
    return pixels, maxval


def _plain_pixels(path: Path, body: bytes, width: int, height: int, maxval: int) -> np.ndarray:
    """The first ``width * height`` pixels of a plain PGM's body (its comments removed).

    Each is an integer in ``0 .. maxval`` (what follows them is not read). Parsed
    by numpy from the bytes, never as a list of tokens: a 4096 x 4096 image is
    16.7 million of them.
    """
    need = width * height
    found = [TOO_LONG.search(body)]
    if body.translate(None, b"0123456789" + PGM_SPACE):  # a byte that is neither
        found.append(NOT_A_DIGIT.search(body))
    bad = min((m.start() for m in found if m is not None), default=None)
    if bad is None:
        pixels = np.fromstring(body, dtype=np.int64, sep=" ")
        if pixels.size < need:
            raise ValidationError(f"{path.name}: {pixels.size} pixels, {width} x {height} needed")
        return pixels[:need]
    end = _token_start(body, bad)
    count = _tokens(body[:end])  # the index of the token at ``bad``
    if count >= need:  # after the pixels: not read
        return np.fromstring(body[:end], dtype=np.int64, sep=" ")[:need]
    token = re.match(rb"[^ \t\n\r\v\f]*", body[end:])
    raise ValidationError(
        f"{path.name}: pixel at image row {count // width}, column {count % width}: "
        f"{_shown(token.group() if token else b'')!r} is not an integer in 0 .. {maxval}"
    )


def _token_start(body: bytes, at: int) -> int:
    """The index in ``body`` where the whitespace-separated token holding ``body[at]`` starts."""
    return max(body.rfind(bytes([c]), 0, at) for c in PGM_SPACE) + 1


def _tokens(body: bytes) -> int:
    """The number of whitespace-separated tokens in ``body``."""
    if not body:
        return 0
    space = IS_PGM_SPACE[np.frombuffer(body, dtype=np.uint8)]
    return int(np.count_nonzero(space[:-1] & ~space[1:])) + (not space[0])


def read_ros_map(path, *, unknown: str = "blocked") -> Raster:
    """The raster of a ROS map_server YAML file and the PGM image it names."""
    path = Path(path)
    data = _read_flat_yaml(path)
    reasons = check_known_keys(data, ROS_KEYS, what="key", where=path.name)
    for key in ROS_KEYS[:-1]:
        if key not in data:
            reasons.append(f"{path.name}: {key}: is required")
    if unknown not in UNKNOWN:
        reasons.append(f"{path.name}: unknown must be 'blocked' or 'free', got {unknown!r}")
    if reasons:
        raise ValidationError(reasons)

    def number(key):
        value = _finite(data[key])
        if value is None:
            reasons.append(
                f"{path.name}: {key}: must be a finite number, got {_shown(repr(data[key]))}"
            )
        return value

    resolution = number("resolution")
    occupied_thresh = number("occupied_thresh")
    free_thresh = number("free_thresh")
    negate = data["negate"]
    origin = data["origin"]
    mode = data.get("mode", "trinary")
    if resolution is not None and not resolution >= MIN_RESOLUTION:
        reasons.append(
            f"{path.name}: resolution: must be at least {MIN_RESOLUTION:g} (world units per "
            f"cell), got {resolution!r}"
        )
    if negate not in (0, 1):
        reasons.append(f"{path.name}: negate: must be 0 or 1, got {negate!r}")
    corner = [_finite(v) for v in origin] if isinstance(origin, list) else []
    x0, y0, yaw = corner if len(corner) == 3 else (None, None, None)
    if x0 is None or y0 is None or yaw is None:
        reasons.append(
            f"{path.name}: origin: must be [x, y, yaw] of finite numbers, got {_shown(origin)}"
        )
    elif yaw != 0:
        reasons.append(f"{path.name}: origin: a rotated map (yaw {yaw}) is not supported")
    if mode not in ("trinary", "scale"):
        reasons.append(f"{path.name}: mode: {mode!r} is not supported (trinary or scale)")
    if (
        occupied_thresh is not None
        and free_thresh is not None
        and not (0 <= free_thresh <= occupied_thresh <= 1)
    ):
        reasons.append(
            f"{path.name}: thresholds must satisfy 0 <= free_thresh <= "
            f"occupied_thresh <= 1, got {free_thresh} and {occupied_thresh}"
        )
    if not isinstance(data["image"], str) or not data["image"]:
        reasons.append(f"{path.name}: image: must be a file name, got {data['image']!r}")
    if reasons:
        raise ValidationError(reasons)
    image = path.parent / data["image"]
    if not image.is_file():
        raise ValidationError(
            f"{path.name}: image: {data['image']!r} not found (looked for {image})"
        )
    pixels, maxval = read_pgm(image)
    # Each check above that gives None also adds a reason, so none is None here.
    assert resolution is not None and x0 is not None and y0 is not None
    _check_geometry(path, x0, y0, resolution, pixels.shape)
    # Each of the maxval + 1 pixel values classified once, then looked up per pixel.
    levels = np.arange(maxval + 1)
    p = levels / maxval if negate else (maxval - levels) / maxval
    occupied = p > occupied_thresh
    free = p < free_thresh
    blocked = (occupied if unknown == "free" else ~free)[pixels]
    return Raster(blocked[::-1], origin=(x0, y0), resolution=resolution)


def _finite(value) -> float | None:
    """``value`` as a finite float, or None (not a number, a bool, infinite, NaN, too large)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    try:
        number = float(value)
    except OverflowError:  # an integer beyond double precision
        return None
    return number if math.isfinite(number) else None


def _check_geometry(path: Path, x0: float, y0: float, resolution: float, shape) -> None:
    """Refuse a map whose corners or cells the model's floating point cannot represent."""
    rows, cols = shape
    x1, y1 = x0 + cols * resolution, y0 + rows * resolution  # inf when it overflows
    largest = max(abs(x0), abs(y0), abs(x1), abs(y1))
    if not largest <= MAX_COORDINATE:
        raise ValidationError(
            f"{path.name}: origin and resolution: the map spans [{x0:g}, {x1:g}] x "
            f"[{y0:g}, {y1:g}] ({cols} x {rows} cells of side {resolution:g}), beyond "
            f"pathbench's limit of +-{MAX_COORDINATE:g} world units"
        )
    if resolution < MIN_RELATIVE_RESOLUTION * largest:
        raise ValidationError(
            f"{path.name}: resolution: {resolution:g} is too fine for a map {largest:g} from "
            f"(0, 0): a cell's side must be at least {MIN_RELATIVE_RESOLUTION:g} of the map's "
            f"largest coordinate ({MIN_RELATIVE_RESOLUTION * largest:g}), or rounding moves its "
            "edges by more than the model's tolerance; move the origin nearer (0, 0)"
        )


def read_map(path, *, unknown: str = "blocked") -> Raster:
    """The raster of a ``.map`` or map_server ``.yaml`` file, by its suffix."""
    path = Path(path)
    if not path.is_file():
        raise ValidationError(f"{path}: no such file")
    suffix = path.suffix.lower()
    if suffix == ".map":
        return read_movingai_map(path)
    if suffix in (".yaml", ".yml"):
        return read_ros_map(path, unknown=unknown)
    raise ValidationError(f"{path.name}: not a map file (expected .map or .yaml)")
