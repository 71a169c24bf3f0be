"""Write an output file all at once: to a temporary name beside it, renamed into place on success.

A failure part-way (a bad frame, a full disk, an interrupt) leaves at most the previous file at
the target, never a truncated one. Videos and figures both write through ``atomic_output``.
"""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Iterator
from pathlib import Path


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on leaving the block without an error it replaces ``path``.

    The temporary keeps the target's extension, so writers that choose a format by suffix still
    work, and it is created with the mode the user's umask gives (``tempfile.mkstemp`` would make
    it private, 0600, and the output would keep that mode after the rename).
    """
    path = Path(path)
    tmp = _temporary_next_to(path)
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()


def _temporary_next_to(path: Path) -> Path:
    """Create an empty, uniquely named file beside ``path`` (same file system, so the rename is atomic)."""
    for _ in range(100):
        candidate = path.with_name(f".{path.name}.{secrets.token_hex(4)}.tmp{path.suffix.lower()}")
        try:
            os.close(os.open(candidate, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666))
        except FileExistsError:
            continue
        return candidate
    raise FileExistsError(f"{path}: could not create a temporary file next to it")
