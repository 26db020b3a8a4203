"""viser's icons read from their archive once: viser 1.1 opens its 1.9 MB zip of 4285 Tabler
icons again for each icon it has not drawn yet (``viser._icons.svg_from_icon``: 15 ms an
icon here, 0.28 s of ``pendant serve``'s start for its 18 icons). :func:`install` gives the
modules that call it a reader that keeps the archive open: the same SVG text, each icon
read once, and kept in the cache folder (:mod:`pendant.web.cache`): a later start opens the
archive only for an icon it has not drawn before (opening it reads its directory of 4285
entries: 30 ms)."""

from __future__ import annotations

import functools
import json
import os
import threading
import zipfile
from collections.abc import Callable
from pathlib import Path

from .cache import SUFFIX, cache_dir, touch, write_atomically

__all__ = ["icon_reader", "install"]

_CALLERS = ("viser._gui_api", "viser._gui_handles")
"""The viser modules that call ``svg_from_icon`` by the name they imported."""

_lock = threading.Lock()
_installed: list[bool] = []  # [True] once install() ran


def install() -> None:
    """Make viser read its icons from one open archive (idempotent). If this viser does not
    have the functions it replaces, nothing changes (its own reader is kept)."""
    with _lock:
        if _installed:
            return
        _installed.append(True)
        try:
            import importlib

            icons = importlib.import_module("viser._icons")
            archive_path = icons.ICONS_DIR / "tabler-icons.zip"
            callers = [importlib.import_module(name) for name in _CALLERS]
        except (ImportError, AttributeError):
            return
        original = getattr(icons, "svg_from_icon", None)
        if original is None or not all(
            getattr(m, "svg_from_icon", None) is original for m in callers
        ):
            return  # another viser than the one this was written for
        svg_from_icon = icon_reader(archive_path, original, _cache_file(archive_path))
        for module in callers:
            module.svg_from_icon = svg_from_icon


def icon_reader(
    archive_path: Path, original: Callable[[str], str], cache_file: Path | None
) -> Callable[[str], str]:
    """viser's ``svg_from_icon`` reading the icons of `cache_file` (a JSON object of SVG
    texts by icon name, or None: no cache) and the others from the zip at `archive_path`,
    kept open; each new icon is added to `cache_file`. An icon the archive does not have is
    left to `original` (viser's own reader, and its error)."""
    known = _read_known(cache_file)
    archive: list[zipfile.ZipFile] = []
    read_lock = threading.Lock()

    @functools.cache
    def svg_from_icon(icon_name) -> str:
        assert isinstance(icon_name, str)
        with read_lock:
            svg = known.get(icon_name)
            if svg is not None:
                return svg
            try:
                if not archive:
                    archive.append(zipfile.ZipFile(archive_path))
                svg = archive[0].read(f"{icon_name}.svg").decode("utf-8")
            except (OSError, KeyError, zipfile.BadZipFile, UnicodeDecodeError):
                return original(icon_name)  # viser's own error, as before
            known[icon_name] = svg
            if cache_file is not None:
                payload = json.dumps(known, sort_keys=True).encode()
                write_atomically(cache_file, lambda f: f.write(payload))
        return svg

    return svg_from_icon


def _cache_file(archive_path: Path) -> Path | None:
    """The icons' cache file for this archive (named by viser's version and the archive's
    size and time), None when caching is off or the archive is missing."""
    folder = cache_dir()
    if folder is None:
        return None
    try:
        import viser

        st = os.stat(archive_path)
    except (ImportError, OSError):
        return None
    return folder / f"icons-viser-{viser.__version__}-{st.st_size}-{st.st_mtime_ns}{SUFFIX}"


def _read_known(cache_file: Path | None) -> dict[str, str]:
    """The SVG texts of `cache_file` by icon name; none when it is missing or not such a
    JSON object."""
    if cache_file is None:
        return {}
    try:
        with open(cache_file, "rb") as f:
            known = json.loads(f.read())
    except (OSError, ValueError):
        return {}
    if not isinstance(known, dict):
        return {}
    touch(cache_file)  # recently used: the last file trimming removes
    return {
        k: v
        for k, v in known.items()
        if isinstance(k, str) and isinstance(v, str) and v.lstrip().startswith("<svg")
    }
