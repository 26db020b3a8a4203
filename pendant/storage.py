"""Saving files so that nothing is lost: atomic replacement with a backup of the previous
version. Used for programs (the pendant saves after every teach) and anything else pendant
writes for its users. A leaf: standard library only."""

from __future__ import annotations

import os
import secrets
from pathlib import Path

__all__ = ["save_text_atomic"]


def save_text_atomic(path: str | os.PathLike, text: str, *, backup: bool = True) -> None:
    """Write `text` to `path` so that a crash at any moment leaves either the old or the new
    file, complete: write a temporary file in the same folder, fsync it, then rename it over
    the target (atomic on POSIX), and fsync the folder. The previous version is kept as
    ``path + '.bak'`` (itself replaced atomically). The text is written as UTF-8 with its own
    line endings; the file keeps its permissions; a symbolic link is followed (the file it
    points to is replaced, the link stays). Saving the text the file already holds changes
    nothing (not even the backup).

    Raises:
        OSError: the folder cannot be written; the file at `path` is then as it was.
    """
    p = Path(os.path.realpath(path))
    folder = p.parent
    data = text.encode("utf-8")
    try:
        mode = p.stat().st_mode & 0o7777
    except FileNotFoundError:
        mode = None  # a new file: 0666 less the umask, as open() would make it

    def write_replace(target: Path, payload: bytes) -> None:
        fd, tmp = _create_temporary(folder, target.name)
        try:
            with os.fdopen(fd, "wb") as f:
                f.write(payload)
                f.flush()
                os.fsync(f.fileno())
            if mode is not None:
                os.chmod(tmp, mode)
            os.replace(tmp, target)
        except BaseException:
            try:
                os.unlink(tmp)
            except FileNotFoundError:
                pass
            raise

    if p.exists():
        old = p.read_bytes()
        if old == data:
            return  # unchanged: nothing to do, the backup stays as it is
        if backup:
            write_replace(p.with_name(p.name + ".bak"), old)
    write_replace(p, data)
    try:
        dfd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)
    except OSError:
        pass  # some filesystems do not allow fsync on a directory


def _create_temporary(folder: Path, name: str) -> tuple[int, str]:
    """A new empty file beside `name`, opened for writing, created with mode 0666 less the
    umask (unlike tempfile.mkstemp's 0600), never an existing one."""
    for _ in range(100):
        tmp = str(folder / f".{name}.{secrets.token_hex(4)}.tmp")
        try:
            return os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666), tmp
        except FileExistsError:
            continue
    raise FileExistsError(f"cannot create a temporary file in {folder}")
