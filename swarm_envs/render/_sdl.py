"""SDL environment switches, kept in one place.

pygame reads ``PYGAME_HIDE_SUPPORT_PROMPT`` when it is imported, and SDL reads ``SDL_VIDEODRIVER`` /
``SDL_AUDIODRIVER`` when the display (or audio) subsystem initialises. Every render module imports
this one before importing pygame.

The offscreen renderer never initialises the display, but it still selects SDL's "dummy" drivers so
that anything else touching pygame in a headless process (``pygame.init()``, a font) does not fail
for want of a display. Because that is an environment variable it would also turn a later human
window into an invisible one, so the variables this module set are remembered and
:func:`use_window_drivers` takes them back before a real window opens. Values the user set are
never touched.
"""

from __future__ import annotations

import os

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import pygame  # noqa: E402  (the variable above must be set first)

_DUMMY_DRIVERS = ("SDL_VIDEODRIVER", "SDL_AUDIODRIVER")
_set_by_us: set[str] = set()


def use_offscreen_drivers() -> None:
    """Select SDL's dummy video/audio drivers unless the user chose drivers or a display is up."""
    if pygame.display.get_init():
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
