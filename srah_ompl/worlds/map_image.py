"""A map's image (PGM P5 or P2, PNG, or anything else Pillow reads) as brightness in [0, 1].

Pillow decodes the image; this module keeps it inside the project's bounds and turns its
errors into one-line :class:`~srah_ompl.worlds.map_input.MapError` messages naming the file:

- the file is read whole as a regular file of at most ``MAX_DATA_BYTES``
  (:func:`~srah_ompl.worlds.map_input.read_map_bytes`) and decoded from memory;
- Pillow's decompression-bomb limit ``PIL.Image.MAX_IMAGE_PIXELS`` is set to
  ``MAX_MAP_PIXELS``, and the size the header states is checked against it before a pixel
  is decoded, so a header announcing a huge image costs nothing;
- a PGM announcing more samples than the file holds is refused before decoding.

Samples are scaled by the format's full scale: ``v / 255`` for 8-bit images, ``v / 65535``
for 16-bit ones. A PGM whose maxval is neither 255 nor 65535 is rescaled by Pillow to the
nearest 8-bit (16-bit above 255) value first, as image libraries (nav2's GraphicsMagick
among them) do; a P5 sample above maxval reads as maxval.
"""

from __future__ import annotations

import io
import warnings
from pathlib import Path

import numpy as np

from srah_ompl.base.limits import MAX_MAP_PIXELS
from srah_ompl.worlds.map_input import MapError, check_map_size, read_map_bytes

__all__ = ["read_image"]

#: Pillow modes read as they are, and the full scale of their samples.
_FULL_SCALE = {"L": 255, "LA": 255, "RGB": 255, "RGBA": 255, "I;16": 65535, "I;16B": 65535,
               "I": 65535}
#: Modes converted first: bilevel to grey, palettes to colours (with alpha when transparent).
_CONVERT = {"1": "L", "P": "RGB", "PA": "RGBA"}
#: Pillow's errors in a PGM's header and in its data, as this module words them.
_HEADER_ERRORS = (("Reached EOF while reading header", "truncated PGM header"),
                  ("invalid literal for int()", "bad PGM header field"),
                  ("Token too long in file header", "PGM header number of more than 10 digits"),
                  ("maxval must be", "PGM maxval must be in [1, 65535]"))
_DATA_ERRORS = (("invalid literal for int()", "PGM (P2) pixel values must be integers"),
                ("Token too long found in data", "PGM pixel value of more than 10 digits"),
                ("Channel value is negative", "PGM (P2) pixel values must be integers"))


def _pillow():
    """PIL.Image, imported on first use (it is slow to import) with the project's bound."""
    from PIL import Image

    Image.MAX_IMAGE_PIXELS = MAX_MAP_PIXELS
    return Image


def _message(path: Path, exc: Exception, known=()) -> str:
    """One line naming the file: Pillow's error in this module's words where it is known."""
    text = exc.args[0].decode("ascii", "replace") if exc.args and isinstance(
        exc.args[0], bytes) else str(exc)
    for pillow, ours in known:
        if text.startswith(pillow):
            return f"{path}: {ours}: {text[:80]}"
    return f"{path}: cannot read the image: {text[:200]}"


def _check_pgm_data(path: Path, data: bytes, image) -> int:
    """Refuse a PGM announcing more samples than it holds; return its maxval."""
    tile = image.tile[0]
    maxval = tile.args[-1] if isinstance(tile.args, tuple) else (
        65535 if tile.args == "I;16B" else 255)
    count = image.size[0] * image.size[1]
    body = data[tile.offset:]
    if tile.codec_name == "ppm_plain":
        found = len(body.split())  # at least as many words as samples (comments aside)
        if found < count:
            raise MapError(f"{path}: PGM data truncated: {count} pixels announced, {found} found")
        return maxval
    width = 1 if maxval < 256 else 2
    if len(body) < count * width:
        raise MapError(f"{path}: PGM data truncated: {count} pixels of {width} byte(s) "
                       f"announced, {len(body) // width} found")
    return maxval


def read_image(path: str | Path) -> np.ndarray:
    """Read a map's image as an (H, W, C) float64 array in [0, 1], top row first.

    C is 1 (grey), 2 (grey and alpha), 3 (colour) or 4 (colour and alpha). A ``.pgm`` or
    ``.pnm`` file must be a PGM (P5 or P2).

    Raises
    ------
    MapError
        On a file that cannot be read, is not an image Pillow reads, states a size above
        MAX_MAP_PIXELS (or an empty one), is truncated, or holds a P2 sample above maxval;
        the message names the file.

    Examples
    --------
    >>> import tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "m.pgm")
    >>> _ = open(f, "w").write("P2\\n3 1\\n4\\n0 2 4\\n")
    >>> read_image(f)[:, :, 0].tolist()  # maxval 4: Pillow rescales to 8 bits first
    [[0.0, 0.5019607843137255, 1.0]]
    """
    path = Path(path)
    data = read_map_bytes(path)
    pgm = path.suffix.lower() in (".pgm", ".pnm")
    if pgm and data[:2] not in (b"P5", b"P2"):
        raise MapError(f"{path}: not a PGM image (magic {data[:2]!r}, expected b'P5' or b'P2')")
    Image = _pillow()
    try:
        with warnings.catch_warnings():  # between the two bounds: refused below, in one line
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            image = Image.open(io.BytesIO(data))
    except Image.DecompressionBombError as exc:
        raise MapError(f"{path}: map image too large: {exc}") from None
    except Exception as exc:  # Pillow raises many kinds for a bad header
        raise MapError(_message(path, exc, _HEADER_ERRORS if pgm else ())) from None
    check_map_size(path, *image.size)
    maxval = _check_pgm_data(path, data, image) if pgm else None
    try:
        if image.mode in _CONVERT:
            mode = _CONVERT[image.mode]
            image = image.convert("RGBA" if "transparency" in image.info else mode)
        pixels = np.asarray(image)
    except Exception as exc:  # a damaged body
        text = str(exc)
        if text.startswith("Channel value too large"):
            value = text.rsplit(" ", 1)[-1]
            raise MapError(f"{path}: PGM pixel value {value} exceeds maxval {maxval}") from None
        raise MapError(_message(path, exc, _DATA_ERRORS if pgm else ())) from None
    if image.mode not in _FULL_SCALE:
        raise MapError(f"{path}: unsupported image mode {image.mode!r} (expected grey or "
                       "colour, with or without alpha)")
    img = pixels.astype(np.float64) / _FULL_SCALE[image.mode]
    return img[:, :, None] if img.ndim == 2 else img
