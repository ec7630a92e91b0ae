"""The payload the scripted behaviours broadcast, and reading it back from inboxes.

Payload slot layout (floats): ``[kind, x, y, a, b, ...]``. ``kind`` says what
the message is; ``x, y`` is the object it is about (estimated from the
sender's GPS and camera); the rest depends on the kind.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swarm_env.radio import PAYLOAD_START, Inbox

NONE = 0.0
CLAIM = 1.0
"""``[CLAIM, x, y]``: I am taking the object at (x, y); leave it to me."""
HELP = 2.0
"""``[HELP, x, y, tx, ty]``: I wait behind the container at (x, y) to push it towards (tx, ty)."""
PARTNER = 3.0
"""``[PARTNER, x, y, tx, ty, finder]``: I am coming to help ``finder`` with that container."""
KIND, X, Y, TX, TY, PEER, READY, LAG = range(8)
"""Payload columns. ``READY``: 1 when in pushing position; ``LAG``: how far from its slot, metres."""


def empty_payload(n_robots: int, size: int) -> np.ndarray:
    """A payload array that says nothing."""
    return np.zeros((n_robots, size))


@dataclass(frozen=True)
class Heard:
    """The payloads each robot received this step, (N, K, P), with who sent them."""

    valid: np.ndarray
    origin: np.ndarray
    payload: np.ndarray

    @classmethod
    def read(cls, inbox: Inbox) -> Heard:
        return cls(valid=inbox.valid, origin=inbox.origin, payload=inbox.content[..., PAYLOAD_START:])

    def of_kind(self, kind: float) -> np.ndarray:
        """(N, K) mask of valid messages of ``kind``."""
        return self.valid & (self.payload[..., KIND] == kind)

    def near(self, kind: float, points: np.ndarray, radius: float) -> np.ndarray:
        """(N, K) mask: messages of ``kind`` about an object within ``radius`` of each robot's point."""
        dx = self.payload[..., X] - points[:, None, 0]
        dy = self.payload[..., Y] - points[:, None, 1]
        return self.of_kind(kind) & (dx * dx + dy * dy <= radius * radius)
