"""swarm_envs.video.save: round trips through mp4 and gif, input validation, no partial files."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import imageio.v3 as iio
import imageio_ffmpeg
import numpy as np
import pytest

from swarm_envs import video


def frames(n: int = 6, height: int = 31, width: int = 45) -> list[np.ndarray]:
    """Distinct frames: a flat colour per frame and a white square walking to the right."""
    out = []
    for i in range(n):
        f = np.zeros((height, width, 3), dtype=np.uint8)
        f[:] = (30 * i, 200 - 20 * i, 90)
        f[5:15, 3 + 4 * i:13 + 4 * i] = 255
        out.append(f)
    return out


def read_mp4(path: Path) -> tuple[dict, list[np.ndarray]]:
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    width, height = meta["size"]
    return meta, [np.frombuffer(b, dtype=np.uint8).reshape(height, width, 3) for b in reader]


def test_mp4_round_trip_pads_odd_sizes_to_even(tmp_path):
    given = frames()
    out = video.save(given, tmp_path / "run.mp4", fps=8)
    assert out == tmp_path / "run.mp4" and isinstance(out, Path)
    meta, back = read_mp4(out)
    assert meta["codec"] == "h264" and meta["pix_fmt"].startswith("yuv420p")
    assert meta["fps"] == pytest.approx(8)
    assert len(back) == len(given)
    assert back[0].shape == (32, 46, 3)  # 31 x 45 padded by one row and one column
    for mine, theirs in zip(given, back, strict=True):
        error = np.abs(theirs[:31, :45].astype(int) - mine).mean()
        assert error < 6, error  # lossy, but the same picture
    assert np.abs(back[0][31, :45].astype(int) - given[0][30]).mean() < 6  # the pad repeats the edge


def test_mp4_keeps_even_sizes_and_accepts_a_4d_array_and_a_generator(tmp_path):
    given = np.stack(frames(4, 24, 32))
    _, back = read_mp4(video.save(given, tmp_path / "a.MP4", fps=5))
    assert len(back) == 4 and back[0].shape == (24, 32, 3)
    _, back = read_mp4(video.save((f for f in given), tmp_path / "b.mp4", fps=np.int64(4)))
    assert len(back) == 4


def test_gif_round_trip(tmp_path):
    given = frames()
    out = video.save(given, str(tmp_path / "run.gif"), fps=10)
    back = iio.imread(out, index=None)
    assert back.shape == (len(given), 31, 45, 3)
    for mine, theirs in zip(given, back, strict=True):
        assert np.abs(theirs.astype(int) - mine).mean() < 3  # few colours: the palette holds them
    assert iio.immeta(out)["duration"] == 100


@pytest.mark.parametrize(
    "bad, message",
    [
        ([], "no frames to write"),
        ([np.zeros((4, 4, 3), np.uint8), np.zeros((4, 6, 3), np.uint8)],
         r"frame 1 has shape \(4, 6, 3\) but frame 0 has \(4, 4, 3\)"),
        ([np.zeros((4, 4, 3), np.uint8), np.zeros((4, 4, 3), np.float64)], "frame 1 has dtype float64"),
        ([np.zeros((4, 4), np.uint8)], r"frame 0 has shape \(4, 4\); frames must be \(H, W, 3\)"),
        ([np.zeros((4, 4, 4), np.uint8)], r"frame 0 has shape \(4, 4, 4\)"),
        (np.zeros((4, 4, 3), np.uint8), "one .T, H, W, 3. array"),
    ],
)
@pytest.mark.parametrize("ext", [".mp4", ".gif"])
def test_bad_frames_raise_and_leave_nothing(tmp_path, bad, message, ext):
    with pytest.raises(ValueError, match=message):
        video.save(bad, tmp_path / f"out{ext}")
    assert list(tmp_path.iterdir()) == []


def test_bad_path_and_fps(tmp_path):
    with pytest.raises(ValueError, match=r"unknown video extension '\.avi'; use one of \.mp4, \.gif"):
        video.save(frames(), tmp_path / "out.avi")
    with pytest.raises(ValueError, match="unknown video extension ''"):
        video.save(frames(), tmp_path / "out")
    for fps in (0, -1, float("nan"), "8", True):
        with pytest.raises(ValueError, match="fps must be a positive number"):
            video.save(frames(), tmp_path / "out.mp4", fps=fps)
    with pytest.raises(FileNotFoundError, match="does not exist"):
        video.save(frames(), tmp_path / "missing" / "out.mp4")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("ext", [".mp4", ".gif"])
def test_a_failure_midway_keeps_the_old_file_and_leaves_no_temporary(tmp_path, ext):
    target = tmp_path / f"episode{ext}"
    target.write_bytes(b"previous video")

    def episode():
        yield from frames(5)
        yield np.zeros((31, 45, 3), np.float32)  # a bad frame deep into the sequence

    with pytest.raises(ValueError, match="frame 5 has dtype float32"):
        video.save(episode(), target)
    assert target.read_bytes() == b"previous video"
    assert sorted(p.name for p in tmp_path.iterdir()) == [target.name]

    def interrupted():
        yield from frames(3)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        video.save(interrupted(), target)
    assert sorted(p.name for p in tmp_path.iterdir()) == [target.name]


def test_the_video_gets_the_usual_file_mode(tmp_path):
    old = os.umask(0o022)
    try:
        out = video.save(frames(2), tmp_path / "run.mp4")
    finally:
        os.umask(old)
    assert stat.S_IMODE(out.stat().st_mode) == 0o644  # not the 0600 of a private temporary file


def test_overwrites_an_existing_file_once_complete(tmp_path):
    target = tmp_path / "run.gif"
    target.write_bytes(b"old")
    video.save(frames(3), target)
    assert iio.imread(target, index=None).shape[0] == 3
