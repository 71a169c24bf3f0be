"""SDL environment switches, kept in one place.

pygame reads ``PYGAME_HIDE_SUPPORT_PROMPT`` when it is imported, and SDL reads ``SDL_VIDEODRIVER`` /
``SDL_AUDIODRIVER`` when the display (or audio) subsystem initialises. Every render module imports
this one before importing pygame.

The offscreen renderer never initialises the display, so it needs no video driver at all. On a
machine without a display (Linux/BSD with neither ``DISPLAY`` nor ``WAYLAND_DISPLAY``) it still
selects SDL's "dummy" drivers, so that anything else touching pygame in that process (``pygame.init()``,
a font, a test opening a window) runs instead of failing for want of a display. The switch happens
when the first renderer is made, not at import: SDL reads the variables only when a subsystem is
initialised, and importing swarm_envs should not change a process's environment. With a display
present nothing is set, so the user's own pygame windows are unaffected. Because a variable set here
would also make a later human window invisible, the variables this module set are remembered and
:func:`use_window_drivers` takes them back before a real window opens. Values the user set are never
touched.
"""

from __future__ import annotations

import os
import sys

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import pygame  # noqa: E402  (the variable above must be set first)

_DUMMY_DRIVERS = ("SDL_VIDEODRIVER", "SDL_AUDIODRIVER")
_set_by_us: set[str] = set()


def headless() -> bool:
    """True where no display server is reachable: an X11/Wayland platform with neither variable set."""
    if sys.platform.startswith(("win", "darwin")):
        return False
    return not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def use_offscreen_drivers() -> None:
    """On a headless machine select SDL's dummy video/audio drivers, unless the user chose drivers."""
    if pygame.display.get_init() or not headless():
        return
    for name in _DUMMY_DRIVERS:
        if name not in os.environ:
            os.environ[name] = "dummy"
            _set_by_us.add(name)


def use_window_drivers() -> None:
    """Undo :func:`use_offscreen_drivers` (only what it set) so a real window can open."""
    if pygame.display.get_init():
        return
    for name in sorted(_set_by_us):
        if os.environ.get(name) == "dummy":
            del os.environ[name]
    _set_by_us.clear()
