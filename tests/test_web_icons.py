"""viser's icons read from one open archive (pendant.web.icons): the same SVG text as
viser's own reader, for every icon the pendant draws, and viser's own error otherwise; kept
in the cache folder, read back without opening the archive, a bad cache file ignored."""

from __future__ import annotations

import importlib
import os

import pytest
import viser

from pendant.web import icons
from pendant.web.cache import SUFFIX

viser_icons = importlib.import_module("viser._icons")
gui_api = importlib.import_module("viser._gui_api")
gui_handles = importlib.import_module("viser._gui_handles")


def test_the_installed_reader_gives_viser_s_own_svgs():
    icons.install()
    icons.install()  # idempotent
    fast = gui_api.svg_from_icon
    assert fast is gui_handles.svg_from_icon
    assert fast is not viser_icons.svg_from_icon  # installed (this viser is the one it knows)
    original = viser_icons.svg_from_icon
    for name in (viser.Icon.PLAYER_PLAY, viser.Icon.PLAYER_STOP, viser.Icon.DEVICE_FLOPPY):
        assert fast(name) == original(name)
        assert fast(name).lstrip().startswith("<svg")


def test_an_unknown_icon_fails_as_in_viser():
    icons.install()
    with pytest.raises(KeyError):
        viser_icons.svg_from_icon("no-such-icon")
    with pytest.raises(KeyError):
        gui_api.svg_from_icon("no-such-icon")


def test_icons_are_read_back_from_the_cache_without_the_archive(tmp_path):
    archive = viser_icons.ICONS_DIR / "tabler-icons.zip"
    original = viser_icons.svg_from_icon
    file = tmp_path / f"icons{SUFFIX}"
    names = (viser.Icon.PLAYER_PLAY, viser.Icon.MAP_PIN)
    first = icons.icon_reader(archive, original, file)
    assert [first(n) for n in names] == [original(n) for n in names]
    assert file.exists()

    def no_viser(name):
        raise AssertionError(f"{name} read again")

    # a missing archive: only the cache can answer
    os.utime(file, (1, 1))  # long unused
    again = icons.icon_reader(tmp_path / "no-such.zip", no_viser, file)
    assert [again(n) for n in names] == [original(n) for n in names]
    assert file.stat().st_mtime > 1e9  # read: marked recently used, the last to be trimmed


@pytest.mark.parametrize("content", [b"", b"not json", b"[1, 2]", b'{"map-pin": 3}'])
def test_a_bad_icon_cache_is_ignored_and_rewritten(tmp_path, content):
    archive = viser_icons.ICONS_DIR / "tabler-icons.zip"
    original = viser_icons.svg_from_icon
    file = tmp_path / f"icons{SUFFIX}"
    file.write_bytes(content)
    reader = icons.icon_reader(archive, original, file)
    assert reader(viser.Icon.MAP_PIN) == original(viser.Icon.MAP_PIN)

    def no_viser(name):
        raise AssertionError(f"{name} not in the rewritten cache")

    # no archive and no viser to fall back on: only the rewritten cache file can answer
    assert icons.icon_reader(tmp_path / "no.zip", no_viser, file)(viser.Icon.MAP_PIN) == (
        original(viser.Icon.MAP_PIN)
    )
