"""Save a sequence of rendered frames as an ``.mp4`` (H.264 through imageio-ffmpeg) or a ``.gif``.

``save`` never leaves a half-written file behind: it writes to a temporary file next to the target
and renames it into place only once the whole video is written, so a bad frame in the middle of a
long episode, a full disk or an interrupt leaves at most the previous file at ``path``.

MP4 uses libx264 with the yuv420p pixel format, which every common player (browsers included)
decodes. That format needs an even width and height, so odd frames are padded by one row/column
repeating the edge pixels. Frames are streamed to ffmpeg, so a long mp4 need not fit in memory.

GIF goes through Pillow: each frame is reduced to a 256-colour palette, delays are whole centiseconds
(8 fps is stored as 120 ms), and Pillow merges identical consecutive frames into one longer frame,
so a GIF may hold fewer frames than were given while playing for the same time.
"""

from __future__ import annotations

import numbers
import os
from collections.abc import Iterable, Iterator
from pathlib import Path

import numpy as np

from swarm_envs.atomic import atomic_output

FORMATS = (".mp4", ".gif")
MP4_CRF = 18  # libx264 constant rate factor: visually lossless for flat-coloured grid pictures


def save(frames: Iterable[np.ndarray], path: str | os.PathLike, fps: float = 8) -> Path:
    """Write ``frames`` (each (H, W, 3) uint8, all the same shape) to ``path``; return it as a Path.

    The format follows the extension (``.mp4`` or ``.gif``, any case). Raises ValueError naming the
    problem for an unknown extension, a non-positive fps, no frames, or a frame of the wrong shape or
    dtype (the first bad frame is named by its index); FileNotFoundError if the directory is missing.
    """
    path = Path(path)
    ext = path.suffix.lower()
    if ext not in FORMATS:
        raise ValueError(f"{path}: unknown video extension {path.suffix!r}; use one of {', '.join(FORMATS)}")
    if not isinstance(fps, numbers.Real) or isinstance(fps, bool) or not np.isfinite(fps) or fps <= 0:
        raise ValueError(f"fps must be a positive number, got {fps!r}")
    fps = float(fps)
    if not path.parent.is_dir():
        raise FileNotFoundError(f"{path}: directory {path.parent} does not exist")

    checked = _checked(frames)
    first = next(checked, None)
    if first is None:
        raise ValueError(f"{path}: no frames to write (the frame sequence is empty)")

    with atomic_output(path) as tmp:
        if ext == ".mp4":
            _write_mp4(tmp, first, checked, fps)
        else:
            _write_gif(tmp, first, checked, fps)
    return path


def _checked(frames: Iterable[np.ndarray]) -> Iterator[np.ndarray]:
    """Yield the frames as arrays, raising ValueError at the first one unlike frame 0 or not RGB uint8."""
    if isinstance(frames, np.ndarray) and frames.ndim != 4:
        raise ValueError(f"frames must be a sequence of (H, W, 3) arrays or one (T, H, W, 3) array, "
                         f"got an array of shape {frames.shape}")
    shape = None
    for i, frame in enumerate(frames):
        frame = np.asarray(frame)
        if frame.dtype != np.uint8:
            raise ValueError(f"frame {i} has dtype {frame.dtype}; frames must be uint8 (0..255)")
        if frame.ndim != 3 or frame.shape[2] != 3 or 0 in frame.shape:
            raise ValueError(f"frame {i} has shape {frame.shape}; frames must be (H, W, 3) RGB")
        if shape is None:
            shape = frame.shape
        elif frame.shape != shape:
            raise ValueError(f"frame {i} has shape {frame.shape} but frame 0 has {shape}; "
                             "all frames must have the same shape")
        yield frame


def _write_mp4(tmp: Path, first: np.ndarray, rest: Iterator[np.ndarray], fps: float) -> None:
    import imageio_ffmpeg

    height, width, _ = first.shape
    odd = bool(height % 2 or width % 2)
    pad = ((0, height % 2), (0, width % 2), (0, 0))
    writer = imageio_ffmpeg.write_frames(
        str(tmp), (width + width % 2, height + height % 2), fps=fps, codec="libx264",
        pix_fmt_out="yuv420p", quality=None, macro_block_size=1, output_params=["-crf", str(MP4_CRF)],
    )
    writer.send(None)  # start ffmpeg
    try:
        for frame in _chain(first, rest):
            writer.send(np.ascontiguousarray(np.pad(frame, pad, mode="edge") if odd else frame))
    finally:
        writer.close()


def _write_gif(tmp: Path, first: np.ndarray, rest: Iterator[np.ndarray], fps: float) -> None:
    import imageio.v3 as iio

    frames = list(_chain(first, rest))
    # GIF stores delays in centiseconds; Pillow rounds the millisecond duration to them.
    iio.imwrite(tmp, frames, extension=".gif", plugin="pillow", duration=1000.0 / fps, loop=0)


def _chain(first: np.ndarray, rest: Iterator[np.ndarray]) -> Iterator[np.ndarray]:
    yield first
    yield from rest
