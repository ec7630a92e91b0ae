"""The payload the scripted behaviours broadcast, and reading it back from inboxes.

Payload slot layout (floats): ``[kind, x, y, a, b, ...]``. ``kind`` says what
the message is; ``x, y`` is the object it is about (estimated from the
sender's GPS and camera); the rest depends on the kind.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swarm_env.errors import ConfigError
from swarm_env.radio import GPS, IR, PAYLOAD_START, Inbox

NONE = 0.0
CLAIM = 1.0
"""``[CLAIM, x, y]``: I am taking the object at (x, y); leave it to me."""
HELP = 2.0
"""``[HELP, x, y, tx, ty]``: I wait behind the container at (x, y) to push it towards (tx, ty)."""
PARTNER = 3.0
"""``[PARTNER, x, y, tx, ty, finder]``: I am coming to help ``finder`` with that container."""
KIND, X, Y, TX, TY, PEER, READY, LAG, SEEN, LANE, DETOUR = range(11)
"""Payload columns. ``READY``: 1 when in pushing position; ``LAG``: how far from its slot, metres;
``SEEN``: 1 when the sender's camera sees the object this step; ``LANE``: the pair's sideways goal offset, m;
``DETOUR``: the angle, radians, by which the pair turns its push line off the goal to work its container
free (0 when it pushes straight for the goal)."""
WIDTH = 11
"""Payload floats the scripted behaviours need (``radio.payload_size`` must be at least this)."""
IN_KIND, IN_X, IN_Y, IN_TX, IN_TY, IN_PEER, IN_READY, IN_LAG, IN_SEEN, IN_LANE, IN_DETOUR = range(
    PAYLOAD_START, PAYLOAD_START + WIDTH
)
"""The same payload columns in a received packet's content (``Inbox.content``), as the compiled controllers
read them."""


def check_payload_size(size: int) -> None:
    """Refuse a radio payload too small for these messages."""
    if size < WIDTH:
        raise ConfigError("radio.payload_size", size, f"at least {WIDTH} for the scripted behaviours' messages")


def empty_payload(n_robots: int, size: int) -> np.ndarray:
    """A payload array that says nothing."""
    return np.zeros((n_robots, size))


def mail(inbox: Inbox) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """An inbox's arrays as the compiled controllers take them: ``valid`` (N, capacity), ``header``
    (N, capacity, 5) and ``content`` (N, capacity, width)."""
    return inbox.valid, inbox.header, inbox.content


@dataclass(frozen=True)
class Heard:
    """The packets each robot received this step, (N, K, ...): payloads, who sent them, through how many
    relays (``hops``), their GPS and IR."""

    valid: np.ndarray
    origin: np.ndarray
    hops: np.ndarray
    payload: np.ndarray
    gps: np.ndarray
    ir: np.ndarray

    @classmethod
    def read(cls, inbox: Inbox) -> Heard:
        content = inbox.content
        return cls(
            valid=inbox.valid,
            origin=inbox.origin,
            hops=inbox.hops,
            payload=content[..., PAYLOAD_START:],
            gps=content[..., GPS],
            ir=content[..., IR],
        )

    def latest_from(self, senders: np.ndarray) -> Packet:
        """Each robot's packet from ``senders[i]`` (-1: nobody), with whether one arrived."""
        mine = self.valid & (self.origin == senders[:, None]) & (senders[:, None] >= 0)
        got = mine.any(axis=1)
        rows, slot = np.arange(len(got)), mine.argmax(axis=1)
        return Packet(payload=self.payload[rows, slot], gps=self.gps[rows, slot], ir=self.ir[rows, slot], heard=got)

    def of_kind(self, kind: float) -> np.ndarray:
        """(N, K) mask of valid messages of ``kind``."""
        return self.valid & (self.payload[..., KIND] == kind)

    def near(self, kinds: tuple[float, ...], points: np.ndarray, radius: float) -> np.ndarray:
        """(N, K) mask: messages of any of ``kinds`` about an object within ``radius`` of each robot's point."""
        kind = self.payload[..., KIND]
        of_kinds = kind == kinds[0]
        for other in kinds[1:]:
            of_kinds |= kind == other
        dx = self.payload[..., X] - points[:, None, 0]
        dy = self.payload[..., Y] - points[:, None, 1]
        return self.valid & of_kinds & (dx * dx + dy * dy <= radius * radius)


@dataclass(frozen=True)
class Packet:
    """One packet per robot, (N, ...); ``heard`` says which robots actually received one."""

    payload: np.ndarray
    gps: np.ndarray
    ir: np.ndarray
    heard: np.ndarray
