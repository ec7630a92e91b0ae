"""Short-range broadcast radio with signal strength, loss, delay and relays.

Every powered robot broadcasts one packet per step (thesis 5.2, 6.1). A
packet carries the sender's GPS position, compass heading, wheel commands,
IR readings and a payload slot that the task and diagnosis layers fill.
Every robot within ``range`` of the transmitter may receive it:

* each copy is lost independently with probability ``loss`` (Bernoulli);
* the received strength is ``reference_strength / r**2`` with log-normal
  relative noise, and the receiver turns it back into a distance,
  ``d_signal = sqrt(reference_strength / strength)`` (eq. 5.2; Webots'
  receiver also gives strength proportional to 1/r^2);
* what is sent at step t arrives at step t + 1 (one-step delay);
* each robot's inbox holds at most ``inbox_capacity`` packets a step; when
  more arrive it keeps the newest (latest origin step, then fewest hops)
  and counts the others as dropped.

Relays (``relays``, or :meth:`Radio.set_relays`) rebroadcast what they
receive, one hop more each time, up to ``hop_limit`` hops. Duplicates are
suppressed with sequence numbers, as in flooding protocols: a robot accepts
a packet only if it is newer than every packet it has accepted from the same
origin, so a relayed copy of something already heard is ignored, and no
copy circulates for ever.

Everything is vectorised over packets; the candidate pairs come from the
step's single KD-tree query (:class:`~swarm_env.neighbours.Neighbours`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from swarm_env.config import RadioConfig
from swarm_env.neighbours import Neighbours
from swarm_env.robot import epuck

GPS = slice(0, 2)
HEADING = 2
WHEELS = slice(3, 5)
IR = slice(5, 5 + epuck.N_IR)
PAYLOAD_START = IR.stop


def content_width(payload_size: int) -> int:
    """Floats in one packet's content."""
    return PAYLOAD_START + payload_size


@dataclass
class Packets:
    """A batch of packet copies, one per (transmitter, receiver)."""

    tx: np.ndarray
    rx: np.ndarray
    origin: np.ndarray
    seq: np.ndarray
    hops: np.ndarray
    strength: np.ndarray
    content: np.ndarray

    @classmethod
    def empty(cls, width: int) -> Packets:
        ints = np.zeros(0, dtype=np.int64)
        return cls(ints, ints, ints, ints, ints, np.zeros(0), np.zeros((0, width)))

    def take(self, index: np.ndarray) -> Packets:
        return Packets(
            self.tx[index],
            self.rx[index],
            self.origin[index],
            self.seq[index],
            self.hops[index],
            self.strength[index],
            self.content[index],
        )

    def __len__(self) -> int:
        return len(self.tx)


class Inbox:
    """What each robot received this step: (N, capacity) arrays, ``valid`` marks used slots."""

    def __init__(self, n_robots: int, capacity: int, width: int) -> None:
        self.valid = np.zeros((n_robots, capacity), dtype=bool)
        self.sender = np.zeros((n_robots, capacity), dtype=np.int64)
        self.origin = np.zeros((n_robots, capacity), dtype=np.int64)
        self.seq = np.zeros((n_robots, capacity), dtype=np.int64)
        self.hops = np.zeros((n_robots, capacity), dtype=np.int64)
        self.strength = np.zeros((n_robots, capacity))
        self.d_signal = np.zeros((n_robots, capacity))
        self.content = np.zeros((n_robots, capacity, width))

    def fill(self, packets: Packets, slot: np.ndarray, reference_strength: float) -> None:
        self.valid[:] = False
        rx = packets.rx
        self.valid[rx, slot] = True
        self.sender[rx, slot] = packets.tx
        self.origin[rx, slot] = packets.origin
        self.seq[rx, slot] = packets.seq
        self.hops[rx, slot] = packets.hops
        self.strength[rx, slot] = packets.strength
        self.d_signal[rx, slot] = np.sqrt(reference_strength / packets.strength)
        self.content[rx, slot] = packets.content


class Radio:
    """The radio of a whole swarm."""

    def __init__(self, config: RadioConfig, n_robots: int) -> None:
        self.config = config
        self.n_robots = n_robots
        self.width = content_width(config.payload_size)
        self.inbox = Inbox(n_robots, config.inbox_capacity, self.width)
        self.dropped = np.zeros(n_robots, dtype=np.int64)
        self.delivered = np.zeros(n_robots, dtype=np.int64)
        self.sent = np.zeros(n_robots, dtype=np.int64)
        self.relay = np.zeros(n_robots, dtype=bool)
        self.relay[list(config.relays)] = True
        self.last_seen = np.full((n_robots, n_robots), -1, dtype=np.int64)
        self.in_flight = Packets.empty(self.width)

    def set_relays(self, robots: np.ndarray, enabled: bool = True) -> None:
        """Turn relaying on or off for the given robots."""
        self.relay[robots] = enabled

    def step(
        self,
        t: int,
        content: np.ndarray,
        radio_on: np.ndarray,
        near: Neighbours,
        rng: np.random.Generator,
    ) -> None:
        """Deliver what was sent last step, then broadcast this step's packets.

        ``content`` is (N, width): each robot's packet content at step ``t``;
        ``radio_on`` says who can send and receive.
        """
        kept = self._deliver(radio_on)
        relayed = self._relay(kept, radio_on)
        own = np.flatnonzero(radio_on)
        tx = np.concatenate((own, relayed.tx))
        outgoing = Packets(
            tx=tx,
            rx=np.zeros_like(tx),
            origin=np.concatenate((own, relayed.origin)),
            seq=np.concatenate((np.full(len(own), t, dtype=np.int64), relayed.seq)),
            hops=np.concatenate((np.zeros(len(own), dtype=np.int64), relayed.hops)),
            strength=np.zeros(len(tx)),
            content=np.concatenate((content[own], relayed.content)),
        )
        self.sent += np.bincount(outgoing.tx, minlength=self.n_robots)
        self.in_flight = self._transmit(outgoing, near, rng)

    def _deliver(self, radio_on: np.ndarray) -> Packets:
        packets = self.in_flight
        fresh = radio_on[packets.rx] & (packets.origin != packets.rx)
        fresh &= packets.seq > self.last_seen[packets.rx, packets.origin]
        packets = packets.take(np.flatnonzero(fresh))
        order = np.lexsort((packets.tx, packets.hops, -packets.seq, packets.origin, packets.rx))
        packets = packets.take(order)
        same = np.zeros(len(packets), dtype=bool)
        same[1:] = (
            (packets.rx[1:] == packets.rx[:-1])
            & (packets.origin[1:] == packets.origin[:-1])
            & (packets.seq[1:] == packets.seq[:-1])
        )
        packets = packets.take(np.flatnonzero(~same))
        order = np.lexsort((packets.origin, packets.hops, -packets.seq, packets.rx))
        packets = packets.take(order)
        group_start = np.searchsorted(packets.rx, packets.rx, side="left")
        slot = np.arange(len(packets)) - group_start
        keep = slot < self.config.inbox_capacity
        self.dropped += np.bincount(packets.rx[~keep], minlength=self.n_robots)
        kept = packets.take(np.flatnonzero(keep))
        slot = slot[keep]
        self.delivered += np.bincount(kept.rx, minlength=self.n_robots)
        np.maximum.at(self.last_seen, (kept.rx, kept.origin), kept.seq)
        self.inbox.fill(kept, slot, self.config.reference_strength)
        return kept

    def _relay(self, kept: Packets, radio_on: np.ndarray) -> Packets:
        again = self.relay[kept.rx] & radio_on[kept.rx] & (kept.hops < self.config.hop_limit)
        relayed = kept.take(np.flatnonzero(again))
        relayed.tx = relayed.rx
        relayed.hops = relayed.hops + 1
        return relayed

    def _transmit(self, outgoing: Packets, near: Neighbours, rng: np.random.Generator) -> Packets:
        owner, pair = near.expand(outgoing.tx)
        rx = near.dst[pair]
        dist = near.dist[pair]
        reach = (rx < self.n_robots) & (dist <= self.config.range)
        if self.config.loss > 0.0:
            reach &= rng.random(len(reach)) >= self.config.loss
        owner, rx, dist = owner[reach], rx[reach], dist[reach]
        strength = self.config.reference_strength / dist**2
        if self.config.strength_noise > 0.0:
            strength = strength * np.exp(self.config.strength_noise * rng.standard_normal(len(strength)))
        copies = outgoing.take(owner)
        copies.rx = rx
        copies.strength = strength
        return copies
