"""pygame drawing of an arena: zones, cylinders, robots with heading and LEDs, radio links.

Only pygame's display module is initialised (``pygame.init()`` would try
the sound card and print ALSA errors on a headless machine). Without a
screen (no ``DISPLAY``), SDL's dummy video driver is used, so "human" mode
runs headless without failing and "rgb_array" never needs a screen.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import numpy as np

from swarm_env.config import ScenarioConfig

if TYPE_CHECKING:
    from swarm_env.simulator import Simulator

SIZE_PX = 600
FLOOR = (235, 235, 235)
WALL = (60, 60, 60)
OBJECT_COLOURS = {"red": (200, 30, 30), "blue": (30, 60, 200), "green": (30, 160, 60)}
ROBOT = (70, 110, 160)
ROBOT_OFF = (150, 150, 150)
LED_ON = (255, 60, 60)
LINK = (120, 180, 240)


class Renderer:
    """Draws a simulator's state; returns RGB arrays, or shows a window."""

    def __init__(self, config: ScenarioConfig, human: bool, show_links: bool = True) -> None:
        if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
            os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
        import pygame

        self._pg = pygame
        pygame.display.init()
        self.config = config
        self.scale = SIZE_PX / config.arena_size
        self.human = human
        self.show_links = show_links
        if human:
            self.screen = pygame.display.set_mode((SIZE_PX, SIZE_PX))
            pygame.display.set_caption(f"swarm_env: {config.name}")
        self.surface = pygame.Surface((SIZE_PX, SIZE_PX))

    def _px(self, xy: np.ndarray) -> tuple[int, int]:
        return int(np.rint(xy[0] * self.scale)), int(np.rint(xy[1] * self.scale))

    def draw(self, sim: Simulator) -> np.ndarray | None:
        """Draw the current state; an (H, W, 3) uint8 array, or None in human mode."""
        pg = self._pg
        surface = self.surface
        surface.fill(FLOOR)
        for zone in self.config.zones:
            if zone.shape == "rect":
                x0 = (zone.center[0] - zone.size[0] / 2) * self.scale
                y0 = (zone.center[1] - zone.size[1] / 2) * self.scale
                rect = pg.Rect(int(x0), int(y0), int(zone.size[0] * self.scale), int(zone.size[1] * self.scale))
                pg.draw.rect(surface, zone.colour, rect)
            else:
                pg.draw.circle(surface, zone.colour, self._px(zone.center), int(zone.radius * self.scale))
        world = sim.world
        objects = self.config.objects
        if objects is not None:
            colour = OBJECT_COLOURS[objects.colour]
            for centre in world.object_pos:
                if objects.collar:
                    outer = int((objects.radius + objects.collar_width) * self.scale)
                    pg.draw.circle(surface, (20, 20, 20), self._px(centre), outer)
                pg.draw.circle(surface, colour, self._px(centre), max(2, int(objects.radius * self.scale)))
        pos, heading = world.robot_pos, world.robot_angle
        if self.show_links:
            inbox = sim.radio.inbox
            receivers, slots = np.nonzero(inbox.valid)
            for rx, slot in zip(receivers, slots, strict=True):
                pg.draw.line(surface, LINK, self._px(pos[rx]), self._px(pos[inbox.sender[rx, slot]]), 1)
        radius_px = max(3, int(self.config.robot.radius * self.scale))
        powered = sim.powered
        for i in range(sim.n_robots):
            centre = self._px(pos[i])
            pg.draw.circle(surface, ROBOT if powered[i] else ROBOT_OFF, centre, radius_px)
            tip = pos[i] + self.config.robot.radius * np.array([np.cos(heading[i]), np.sin(heading[i])])
            pg.draw.line(surface, (255, 255, 255), centre, self._px(tip), 2)
            if sim.leds[i].any():
                pg.draw.circle(surface, LED_ON, centre, max(2, radius_px // 3))
        pg.draw.rect(surface, WALL, pg.Rect(0, 0, SIZE_PX, SIZE_PX), 3)
        if self.human:
            self.screen.blit(surface, (0, 0))
            pg.event.pump()
            pg.display.flip()
            return None
        return np.transpose(pg.surfarray.array3d(surface), (1, 0, 2)).copy()

    def close(self) -> None:
        self._pg.display.quit()
