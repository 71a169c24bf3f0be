"""A real pygame window for ``render_mode="human"``, opened lazily on the first ``show``."""

from __future__ import annotations

import numpy as np
import pygame

from swarm_envs.render import _sdl

SCREEN_FRACTION = 0.9  # frames larger than this share of the desktop are scaled down to fit


class HumanWindow:
    """Shows (H, W, 3) uint8 frames. Closing the window by hand makes later ``show`` calls no-ops."""

    def __init__(self, title: str = "swarm-envs") -> None:
        self.title = title
        self._screen: pygame.Surface | None = None
        self._frame_size: tuple[int, int] | None = None  # (width, height) of the frames shown
        self._clock: pygame.time.Clock | None = None
        self._closed_by_user = False

    @property
    def is_open(self) -> bool:
        return self._screen is not None

    def show(self, frame: np.ndarray, fps: float | None = None) -> bool:
        """Display ``frame``; wait to hold ``fps`` if given. Returns False once the user closed the window."""
        frame = np.asarray(frame)
        if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
            raise ValueError(f"frame must be (H, W, 3) uint8, got {frame.shape} {frame.dtype}")
        if self._closed_by_user:
            return False
        size = (frame.shape[1], frame.shape[0])
        if self._screen is None or size != self._frame_size:
            self._open(size)
        for event in pygame.event.get():
            if event.type == pygame.QUIT:
                self.close()
                self._closed_by_user = True
                return False
        image = frame.swapaxes(0, 1)  # surfarray is (x, y)
        if self._screen.get_size() == size:
            pygame.surfarray.blit_array(self._screen, image)
        else:
            pygame.transform.smoothscale(pygame.surfarray.make_surface(image), self._screen.get_size(),
                                         self._screen)
        pygame.display.flip()
        if fps:
            self._clock.tick(fps)
        return True

    def close(self) -> None:
        if self._screen is not None:
            pygame.display.quit()
            self._screen = None

    def __enter__(self) -> HumanWindow:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _open(self, size: tuple[int, int]) -> None:
        if not pygame.display.get_init():
            _sdl.use_window_drivers()
            pygame.display.init()
        scale = 1.0
        desktops = pygame.display.get_desktop_sizes()
        if desktops and min(desktops[0]) > 0:
            scale = min(1.0, *(SCREEN_FRACTION * d / s for d, s in zip(desktops[0], size, strict=True)))
        window = (max(int(size[0] * scale), 1), max(int(size[1] * scale), 1))
        self._screen = pygame.display.set_mode(window)
        pygame.display.set_caption(self.title)
        self._frame_size = size
        self._clock = self._clock or pygame.time.Clock()
