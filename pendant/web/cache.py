"""The web pendant's cache folder: what ``pendant serve`` would otherwise compute at every
start (the robot's drawing, :mod:`pendant.web.robot_drawing`; viser's icons,
:mod:`pendant.web.icons`).

The folder is ``$PENDANT_CACHE_DIR`` (empty or ``off``: no cache), else
``$XDG_CACHE_HOME/pendant``, else ``~/.cache/pendant``. Files are written atomically (a
temporary file renamed), the folder is kept under :data:`CACHE_LIMIT` bytes (the least
recently used files go first; only pendant's own, named ``*.pcache``, are ever removed), and
a folder that cannot be written only means computing again at the next start: nothing is
ever an error.
"""

from __future__ import annotations

import os
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

__all__ = ["CACHE_ENV", "CACHE_LIMIT", "SUFFIX", "cache_dir", "touch", "trim", "write_atomically"]

CACHE_ENV = "PENDANT_CACHE_DIR"
"""Environment variable naming the cache folder (empty or ``off``: no cache)."""
CACHE_LIMIT = 256 * 1024 * 1024
"""Most bytes the cache folder keeps [B] (a UR5's visual drawing is about 4 MB)."""
SUFFIX = ".pcache"
"""Every cache file's name ends so (the folder may hold other files: they are left alone)."""
_TEMPORARY = ".tmp-"
_STALE = 3600.0  # [s] a temporary file this old was left by a process that died writing it


def cache_dir() -> Path | None:
    """The cache folder (not created here), None when caching is off."""
    value = os.environ.get(CACHE_ENV)
    if value is not None:
        return None if value.strip() in ("", "off") else Path(value)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "pendant"


def write_atomically(file: Path, write: Callable[[BinaryIO], None]) -> bool:
    """Make `file` (in the cache folder, named ``*.pcache``) from what `write` writes to a
    temporary file beside it, renamed when complete, then trim the folder; False, and
    nothing left behind, when the folder cannot be written."""
    if not file.name.endswith(SUFFIX):
        raise ValueError(f"a cache file's name ends in {SUFFIX}: {file.name}")
    tmp = None
    try:
        file.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=file.parent, prefix=_TEMPORARY, suffix=SUFFIX)
        with os.fdopen(fd, "wb") as f:
            write(f)
        os.replace(tmp, file)
        tmp = None
    except OSError:
        return False  # a read-only or full folder
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass
    trim(file.parent, keep=file)
    return True


def touch(file: Path) -> None:
    """Mark `file` recently used (kept when the folder is trimmed)."""
    try:
        os.utime(file)
    except OSError:
        pass


def trim(folder: Path, *, keep: Path, limit: int | None = None) -> None:
    """Remove the least recently used cache files (``*.pcache``) of the folder until they
    take at most `limit` bytes (:data:`CACHE_LIMIT`), and temporary files left by a process
    that died writing them; `keep` stays."""
    limit = CACHE_LIMIT if limit is None else limit
    entries = []
    try:
        names = [n for n in os.listdir(folder) if n.endswith(SUFFIX)]
    except OSError:
        return
    now = time.time()
    for name in names:
        p = folder / name
        try:
            st = p.stat()
        except OSError:
            continue
        if name.startswith(_TEMPORARY):
            if now - st.st_mtime > _STALE:
                try:
                    p.unlink()
                except OSError:
                    pass
        elif p.is_file():
            entries.append((st.st_mtime, st.st_size, p))
    total = sum(size for _, size, _ in entries)
    for _, size, p in sorted(entries, key=lambda e: e[0]):
        if total <= limit:
            break
        if p == keep:
            continue
        try:
            p.unlink()
            total -= size
        except OSError:
            pass
