"""pygame drawing of an arena and its fault story: zones, cylinders, robots with heading, state and id,
radio links, where a faulty GPS puts its robot, and a side panel with the time, the task, a legend and a
scale bar.

Each robot is coloured by its state, as the swarm and the ground truth know it: healthy; faulty and not
yet announced (ground truth: the fault has begun); suspected by some robot; announced; shut down (or
flat); halted as a relay bridge; or pushed aside, with a line to its mitigator. A robot whose GPS reading
lies more than :data:`GPS_MARK_GAP` from where it is gets a cross at the reading, joined to the robot.

Only pygame's display and font modules are initialised (``pygame.init()`` would try the sound card and
print ALSA errors on a headless machine). Without a screen (no ``DISPLAY``), SDL's dummy video driver is
used, so "human" mode runs headless without failing and "rgb_array" never needs a screen.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import numpy as np

from swarm_env.config import ScenarioConfig
from swarm_env.errors import ConfigError

if TYPE_CHECKING:
    from swarm_env.simulator import Simulator

SIZE_PX = 600
"""The arena's side in pixels."""
PANEL_PX = 190
"""The side panel's width in pixels: frames are SIZE_PX high and SIZE_PX + PANEL_PX wide."""
FLOOR = (235, 235, 235)
WALL = (60, 60, 60)
PANEL = (250, 250, 250)
TEXT = (30, 30, 30)
OBJECT_COLOURS = {"red": (200, 30, 30), "blue": (30, 60, 200), "green": (30, 160, 60)}
LED_ON = (255, 60, 60)
LINK = (120, 180, 240)
GPS_MARK = (220, 0, 120)
GPS_MARK_GAP = 0.02
"""Metres between a robot's GPS reading and its position beyond which the reading is drawn."""
STATES: dict[str, tuple[int, int, int]] = {
    "healthy": (70, 110, 160),
    "faulty, not announced": (240, 140, 20),
    "suspected": (230, 200, 20),
    "announced": (200, 40, 40),
    "shut down or flat": (150, 150, 150),
    "pushed aside": (150, 70, 170),
    "relay bridge": (20, 150, 140),
}
"""Each robot state's colour, in the legend's order (a robot in several takes the last)."""
SCALE_BARS = (0.05, 0.1, 0.2, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0)
"""Metres a scale bar may stand for: the longest that fits the panel is drawn."""


def robot_states(sim: Simulator) -> np.ndarray:
    """(N,) index into :data:`STATES` of each robot's state (the later state wins)."""
    names = list(STATES)
    state = np.zeros(sim.n_robots, dtype=np.intp)
    for fault in sim.faults.truth() if sim.faults.any else []:
        if fault["active"]:
            state[fault["robot"]] = names.index("faulty, not announced")
    detector = sim.detector
    if detector is not None:
        state[np.asarray(detector.pairs, dtype=np.intp).reshape(-1, 2)[:, 1]] = names.index("suspected")
        state[detector.announced] = names.index("announced")
    state[~sim.powered] = names.index("shut down or flat")
    state[list(sim.pushes.values())] = names.index("pushed aside")
    state[sim.halted] = names.index("relay bridge")
    return state


def scale_bar(pixels_per_metre: float, room_px: float) -> float:
    """The longest of :data:`SCALE_BARS` (metres) whose bar fits in ``room_px`` pixels."""
    fitting = [m for m in SCALE_BARS if m * pixels_per_metre <= room_px]
    return fitting[-1] if fitting else SCALE_BARS[0]


RENDER_MODES = ("human", "rgb_array")


class RenderSlot:
    """The render hook the PettingZoo and Gymnasium envs share: a checked ``render_mode``, and a
    :class:`Renderer` made on the first draw (so that pygame loads only when something is drawn) and
    closed with the env."""

    def __init__(self, config: ScenarioConfig, render_mode: str | None) -> None:
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise ConfigError("render_mode", render_mode, f"None or one of {RENDER_MODES}")
        self.config = config
        self.mode = render_mode
        self._renderer: Renderer | None = None

    def draw(self, sim: Simulator) -> np.ndarray | None:
        """The frame of ``sim``'s arena (``None`` when the env renders nothing)."""
        if self.mode is None:
            return None
        if self._renderer is None:
            self._renderer = Renderer(self.config, human=self.mode == "human")
        return self._renderer.draw(sim)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


class Renderer:
    """Draws a simulator's state; returns RGB arrays, or shows a window."""

    def __init__(self, config: ScenarioConfig, human: bool, show_links: bool = True) -> None:
        if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
            os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
        import pygame

        self._pg = pygame
        pygame.display.init()
        pygame.font.init()
        self.font = pygame.font.Font(None, 18)
        self.small = pygame.font.Font(None, 14)
        self.config = config
        self.scale = SIZE_PX / config.arena_size
        self.human = human
        self.show_links = show_links
        width = SIZE_PX + PANEL_PX
        if human:
            self.screen = pygame.display.set_mode((width, SIZE_PX))
            pygame.display.set_caption(f"swarm_env: {config.name}")
        self.surface = pygame.Surface((width, SIZE_PX))

    def _px(self, xy: np.ndarray) -> tuple[int, int]:
        return int(np.rint(xy[0] * self.scale)), int(np.rint(xy[1] * self.scale))

    def draw(self, sim: Simulator) -> np.ndarray | None:
        """Draw the current state; an (H, W, 3) uint8 array, or None in human mode."""
        pg = self._pg
        surface = self.surface
        surface.fill(FLOOR)
        surface.set_clip(pg.Rect(0, 0, SIZE_PX, SIZE_PX))
        self._draw_zones()
        self._draw_objects(sim)
        if self.show_links:
            self._draw_links(sim)
        self._draw_robots(sim)
        pg.draw.rect(surface, WALL, pg.Rect(0, 0, SIZE_PX, SIZE_PX), 3)
        surface.set_clip(None)
        self._draw_panel(sim)
        if self.human:
            self.screen.blit(surface, (0, 0))
            pg.event.pump()
            pg.display.flip()
            return None
        return np.transpose(pg.surfarray.array3d(surface), (1, 0, 2)).copy()

    def _draw_zones(self) -> None:
        pg = self._pg
        for zone in self.config.zones:
            if zone.shape == "rect":
                x0 = (zone.center[0] - zone.size[0] / 2) * self.scale
                y0 = (zone.center[1] - zone.size[1] / 2) * self.scale
                rect = pg.Rect(int(x0), int(y0), int(zone.size[0] * self.scale), int(zone.size[1] * self.scale))
                pg.draw.rect(self.surface, zone.colour, rect)
            else:
                pg.draw.circle(self.surface, zone.colour, self._px(zone.center), int(zone.radius * self.scale))

    def _draw_objects(self, sim: Simulator) -> None:
        objects = self.config.objects
        if objects is None:
            return
        pg = self._pg
        colour = OBJECT_COLOURS[objects.colour]
        for centre in sim.world.object_pos:
            if objects.collar:
                outer = int((objects.radius + objects.collar_width) * self.scale)
                pg.draw.circle(self.surface, (20, 20, 20), self._px(centre), outer)
            pg.draw.circle(self.surface, colour, self._px(centre), max(2, int(objects.radius * self.scale)))

    def _draw_links(self, sim: Simulator) -> None:
        pos, inbox = sim.world.robot_pos, sim.radio.inbox
        receivers, slots = np.nonzero(inbox.valid)
        for rx, slot in zip(receivers, slots, strict=True):
            self._pg.draw.line(self.surface, LINK, self._px(pos[rx]), self._px(pos[inbox.sender[rx, slot]]), 1)

    def _draw_robots(self, sim: Simulator) -> None:
        pg = self._pg
        pos, heading = sim.world.robot_pos, sim.world.robot_angle
        colours = list(STATES.values())
        state = robot_states(sim)
        for mitigator, pushed in sim.pushes.items():
            pg.draw.line(self.surface, colours[list(STATES).index("pushed aside")], self._px(pos[mitigator]),
                         self._px(pos[pushed]), 2)
        off = np.hypot(*(sim.gps - pos).T) > GPS_MARK_GAP
        radius_px = max(3, int(self.config.robot.radius * self.scale))
        for i in range(sim.n_robots):
            centre = self._px(pos[i])
            if off[i]:
                reading = self._px(sim.gps[i])
                pg.draw.line(self.surface, GPS_MARK, centre, reading, 1)
                x, y = reading
                pg.draw.line(self.surface, GPS_MARK, (x - 4, y - 4), (x + 4, y + 4), 2)
                pg.draw.line(self.surface, GPS_MARK, (x - 4, y + 4), (x + 4, y - 4), 2)
            pg.draw.circle(self.surface, colours[state[i]], centre, radius_px)
            tip = pos[i] + self.config.robot.radius * np.array([np.cos(heading[i]), np.sin(heading[i])])
            pg.draw.line(self.surface, (255, 255, 255), centre, self._px(tip), 2)
            if sim.leds[i].any():
                pg.draw.circle(self.surface, LED_ON, centre, max(2, radius_px // 3))
            label = self.small.render(str(i), True, TEXT)
            self.surface.blit(label, (centre[0] + radius_px - 1, centre[1] - radius_px - 6))

    def _draw_panel(self, sim: Simulator) -> None:
        pg = self._pg
        left = SIZE_PX + 10
        pg.draw.rect(self.surface, PANEL, pg.Rect(SIZE_PX, 0, PANEL_PX, SIZE_PX))
        lines = [f"{self.config.name}", f"t = {sim.time:.1f} s", *self._task_lines(sim)]
        state = robot_states(sim)
        names = list(STATES)
        counts = {name: int(np.count_nonzero(state == k)) for k, name in enumerate(names)}
        y = 10
        for line in lines:
            self.surface.blit(self.font.render(line, True, TEXT), (left, y))
            y += 20
        y += 10
        for name, colour in STATES.items():
            pg.draw.circle(self.surface, colour, (left + 7, y + 6), 6)
            self.surface.blit(self.small.render(f"{name} ({counts[name]})", True, TEXT), (left + 18, y + 1))
            y += 18
        marks = ((GPS_MARK, "GPS reading, if off"), (LINK, "radio link"))
        for colour, name in marks:
            pg.draw.line(self.surface, colour, (left, y + 6), (left + 14, y + 6), 2)
            self.surface.blit(self.small.render(name, True, TEXT), (left + 18, y + 1))
            y += 18
        metres = scale_bar(self.scale, PANEL_PX - 30)
        bar_px = round(metres * self.scale)
        y = SIZE_PX - 30
        pg.draw.line(self.surface, TEXT, (left, y), (left + bar_px, y), 3)
        for x in (left, left + bar_px):
            pg.draw.line(self.surface, TEXT, (x, y - 5), (x, y + 5), 2)
        self.surface.blit(self.small.render(f"{metres:g} m", True, TEXT), (left, y + 8))

    def _task_lines(self, sim: Simulator) -> list[str]:
        """The task's progress in words: what it has delivered, loaded or collected."""
        info = sim.task.info()
        objects = len(self.config.objects.positions) if self.config.objects is not None else 0
        words = [f"{key} {info[key]}/{objects}" for key in ("delivered", "loaded", "collected") if key in info]
        return words + (["completed"] if sim.task.completed else [])

    def close(self) -> None:
        self._pg.display.quit()
