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

Per-robot transmitter state, set by faults and recovery: ``Radio.sending``
(a mute or bridging robot sends nothing of its own but still receives and
relays) and ``Radio.extra_loss`` (a failing transmitter loses more).

Relays (``RadioConfig.relays``, or the ``Radio.relay`` mask) rebroadcast what they
receive, one hop more each time, up to ``hop_limit`` hops. Duplicates are
suppressed with sequence numbers, as in flooding protocols: a robot accepts
a packet only if it is newer than every packet it has accepted from the same
origin, so a relayed copy of something already heard is ignored, and no
copy circulates for ever.

Packets are rows of two arrays: integers (transmitter, receiver, origin,
sequence number, hops) and floats (strength, then the content). Everything
is vectorised over packet copies; the candidate pairs come from the step's
single pair query (:class:`~swarm_env.neighbours.Neighbours`). Without
relays no duplicate can arise and the copies are generated already grouped
by receiver, so that common case skips the sorting and the filtering. The
broadcast, the relays' rebroadcast and the delivery (with the filtering and
sorting of relayed copies) run as compiled kernels, equal bit for bit to the
numpy code beside them (``swarm_env/compiled.py``); the loss and the
strength noise's draws stay in numpy, and so does the noise's ``exp``
unless ``compiled.LIBM_MATH`` says numpy's ``exp`` rounds as libm's here
(on some CPUs it does not).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from swarm_env import compiled
from swarm_env.config import RadioConfig
from swarm_env.neighbours import Neighbours, ragged_members
from swarm_env.robot import epuck

# Columns of a packet's integer row.
TX, RX, ORIGIN, SEQ, HOPS = range(5)
# Columns of a packet's float row: strength, then the content.
STRENGTH = 0
GPS = slice(0, 2)
HEADING = 2
WHEELS = slice(3, 5)
IR = slice(5, 5 + epuck.N_IR)
PAYLOAD_START = IR.stop


def content_width(payload_size: int) -> int:
    """Floats in one packet's content."""
    return PAYLOAD_START + payload_size


def pack(gps: np.ndarray, compass: np.ndarray, wheels: np.ndarray, ir: np.ndarray, payload: np.ndarray) -> np.ndarray:
    """Each robot's packet content, (N, width): GPS (N, 2), compass (N,), wheel commands (N, 2), IR (N, 8)
    and payload (N, payload_size), in the columns above. A compiled kernel unless ``SWARM_ENV_COMPILED=0``."""
    if compiled.ENABLED:
        content = np.empty((len(compass), PAYLOAD_START + payload.shape[1]))
        pack_into(gps, compass, wheels, ir, payload, content)
        return content
    return pack_numpy(gps, compass, wheels, ir, payload)


def pack_numpy(
    gps: np.ndarray, compass: np.ndarray, wheels: np.ndarray, ir: np.ndarray, payload: np.ndarray
) -> np.ndarray:
    """The numpy reference of :func:`pack`."""
    content = np.empty((len(compass), PAYLOAD_START + payload.shape[1]))
    content[:, GPS] = gps
    content[:, HEADING] = compass
    content[:, WHEELS] = wheels
    content[:, IR] = ir
    content[:, PAYLOAD_START:] = payload
    return content


@numba.njit(cache=True)
def pack_into(
    gps: np.ndarray, compass: np.ndarray, wheels: np.ndarray, ir: np.ndarray, payload: np.ndarray, content: np.ndarray
) -> None:
    """:func:`pack_numpy` as one loop over robots, into ``content`` (N, width), which the caller allocates
    (docs/architecture.md, "Compiled kernels")."""
    n, n_payload = compass.shape[0], payload.shape[1]
    for i in range(n):
        content[i, GPS.start], content[i, GPS.start + 1] = gps[i, 0], gps[i, 1]
        content[i, HEADING] = compass[i]
        content[i, WHEELS.start], content[i, WHEELS.start + 1] = wheels[i, 0], wheels[i, 1]
        for s in range(IR.stop - IR.start):
            content[i, IR.start + s] = ir[i, s]
        for s in range(n_payload):
            content[i, PAYLOAD_START + s] = payload[i, s]


class Inbox:
    """What each robot received this step, as (N, capacity) arrays; ``valid`` marks used slots.

    The same packets are also kept as flat rows, grouped by receiver in slot
    order (the order of ``np.nonzero(valid)``), for layers that go through
    every packet: ``packet_header``, ``packet_body``, ``packet_slot`` and
    ``packet_d_signal``. With the kernels they are views of rows the radio
    fills again next step (:class:`PacketRows`), so a layer that keeps them
    past the step copies them.
    """

    def __init__(self, n_robots: int, capacity: int, width: int) -> None:
        self.valid = np.zeros((n_robots, capacity), dtype=bool)
        self.header = np.zeros((n_robots, capacity, 5), dtype=np.int64)
        self.body = np.zeros((n_robots, capacity, 1 + width))
        self.d_signal = np.zeros((n_robots, capacity))
        self.packet_header = np.zeros((0, 5), dtype=np.int64)
        self.packet_body = np.zeros((0, 1 + width))
        self.packet_slot = np.zeros(0, dtype=np.intp)
        self.packet_d_signal = np.zeros(0)
        self.relayed_any = False
        """Whether this step's packets may include relayed copies (``hops`` > 0); when False, none does."""

    @property
    def sender(self) -> np.ndarray:
        """The transmitter of each packet (the relay, for relayed ones)."""
        return self.header[..., TX]

    @property
    def origin(self) -> np.ndarray:
        return self.header[..., ORIGIN]

    @property
    def seq(self) -> np.ndarray:
        """The step at which the origin sent the packet."""
        return self.header[..., SEQ]

    @property
    def hops(self) -> np.ndarray:
        return self.header[..., HOPS]

    @property
    def strength(self) -> np.ndarray:
        return self.body[..., STRENGTH]

    @property
    def content(self) -> np.ndarray:
        return self.body[..., 1:]

    def fill(self, header: np.ndarray, body: np.ndarray, slot: np.ndarray, reference_strength: float) -> None:
        rx = header[:, RX]
        d_signal = np.sqrt(reference_strength / body[:, STRENGTH])
        self.valid[:] = False
        self.valid[rx, slot] = True
        self.header[rx, slot] = header
        self.body[rx, slot] = body
        self.d_signal[rx, slot] = d_signal
        self.keep_rows(header, body, slot, d_signal)

    def keep_rows(self, header: np.ndarray, body: np.ndarray, slot: np.ndarray, d_signal: np.ndarray) -> None:
        """Store this step's packets as flat rows too (the slots were filled by :meth:`fill` or a kernel)."""
        self.packet_header, self.packet_body, self.packet_slot, self.packet_d_signal = header, body, slot, d_signal


class PacketRows:
    """Rows of packets that a compiled kernel fills step after step instead of returning new arrays
    (which numba boxes through a Python call, about 1 us each): integer and float rows, and for
    delivered packets their slots and signal distances. Grown when a step needs more rows; what was
    read from them is valid until their next fill."""

    def __init__(self, rows: int, width: int) -> None:
        self.width = width
        self.grow(rows)

    def grow(self, rows: int) -> None:
        self.header = np.empty((rows, 5), dtype=np.int64)
        self.body = np.empty((rows, 1 + self.width))
        self.slot = np.empty(rows, dtype=np.int64)
        self.d_signal = np.empty(rows)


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
        self.relayed = np.zeros(n_robots, dtype=np.int64)
        """Packets each robot accepted through a relay (one hop or more): ones it did not hear from their origin."""
        self.relay = np.zeros(n_robots, dtype=bool)
        self.relay[list(config.relays)] = True
        self.sending = np.ones(n_robots, dtype=bool)
        """Robots whose own packets go out (a mute or bridging robot still receives and relays)."""
        self.extra_loss = np.zeros(n_robots)
        """Per-transmitter loss on top of ``config.loss`` (a failing transmitter)."""
        self.last_seen = np.full((n_robots, n_robots), -1, dtype=np.int64)
        self._relayed_in_flight = False
        self._header = np.zeros((0, 5), dtype=np.int64)
        self._body = np.zeros((0, 1 + self.width))
        self._sent_rows = PacketRows(16 * n_robots, self.width)
        """The compiled broadcast's rows: this step's packets in flight are views of them (or copies, after loss)."""
        self._kept_rows = PacketRows(4 * n_robots, self.width)
        """The compiled delivery's rows: the inbox's flat rows are views of them."""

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
        relaying = (
            self.config.hop_limit > 0
            and bool(np.count_nonzero(self.relay))
            and bool(np.count_nonzero(self.relay & radio_on))
        )
        header, body = self._deliver(radio_on)
        own_header, own_body = self._broadcast(t, content, radio_on, near, rng)
        self._relayed_in_flight = False
        if relaying:
            relay_header, relay_body = self._relay(header, body, radio_on, near, rng)
            self._relayed_in_flight = len(relay_header) > 0
            own_header = np.concatenate((own_header, relay_header))
            own_body = np.concatenate((own_body, relay_body))
        self._header, self._body = own_header, own_body

    def _deliver(self, radio_on: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        header, body = self._header, self._body
        relayed = self._relayed_in_flight
        self.inbox.relayed_any = relayed
        if compiled.ENABLED:
            inbox = self.inbox
            if relayed:
                header, body = _fresh_newest_unique_compiled(header, body, radio_on, self.last_seen)
            rows = self._kept_rows
            while True:
                n_kept = _deliver_into(
                    header, body, radio_on, relayed, self.config.inbox_capacity, self.config.reference_strength,
                    self.dropped, self.delivered, self.relayed, self.last_seen, inbox.valid, inbox.header,
                    inbox.body, inbox.d_signal, rows.header, rows.body, rows.slot, rows.d_signal,
                )
                if n_kept >= 0:
                    break
                rows.grow(-2 * n_kept)
            header, body = rows.header[:n_kept], rows.body[:n_kept]
            inbox.keep_rows(header, body, rows.slot[:n_kept], rows.d_signal[:n_kept])
            return header, body
        rx = header[:, RX]
        if relayed:
            origin = header[:, ORIGIN]
            fresh = radio_on[rx] & (origin != rx) & (header[:, SEQ] > self.last_seen[rx, origin])
        else:
            fresh = radio_on[rx]
        if not fresh.all():
            header, body = header[fresh], body[fresh]
        if relayed:
            header, body = self._newest_unique(header, body)
        rx = header[:, RX]
        counts = np.bincount(rx, minlength=self.n_robots)
        slot = np.arange(len(rx)) - (np.cumsum(counts) - counts)[rx]
        capacity = self.config.inbox_capacity
        if counts.max(initial=0) > capacity:
            keep = slot < capacity
            self.dropped += np.bincount(rx[~keep], minlength=self.n_robots)
            header, body, slot = header[keep], body[keep], slot[keep]
            counts = np.minimum(counts, capacity)
        self.delivered += counts
        if relayed:
            self.relayed += np.bincount(header[header[:, HOPS] > 0, RX], minlength=self.n_robots)
            np.maximum.at(self.last_seen, (header[:, RX], header[:, ORIGIN]), header[:, SEQ])
        else:
            self.last_seen[header[:, RX], header[:, ORIGIN]] = header[:, SEQ]
        self.inbox.fill(header, body, slot, self.config.reference_strength)
        return header, body

    @staticmethod
    def _newest_unique(header: np.ndarray, body: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """One copy (fewest hops) per (receiver, origin, seq), grouped by receiver, newest first."""
        rx, origin, seq, hops = header[:, RX], header[:, ORIGIN], header[:, SEQ], header[:, HOPS]
        order = np.lexsort((hops, -seq, origin, rx))
        header, body = header[order], body[order]
        repeat = np.zeros(len(header), dtype=bool)
        repeat[1:] = np.all(header[1:, [RX, ORIGIN, SEQ]] == header[:-1, [RX, ORIGIN, SEQ]], axis=1)
        header, body = header[~repeat], body[~repeat]
        order = np.lexsort((header[:, ORIGIN], header[:, HOPS], -header[:, SEQ], header[:, RX]))
        return header[order], body[order]

    def _links(self, near: Neighbours, radio_on: np.ndarray) -> np.ndarray:
        """Pairs that can carry a packet this step, as indices into ``near``'s pairs."""
        n = self.n_robots
        links = np.flatnonzero((near.src < n) & (near.dst < n) & (near.dist <= self.config.range))
        return links[radio_on[near.src[links]] & radio_on[near.dst[links]]]

    def _broadcast(
        self, t: int, content: np.ndarray, radio_on: np.ndarray, near: Neighbours, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        """Every powered robot's own packet, one copy per robot in range, grouped by receiver."""
        if compiled.ENABLED:
            rows = self._sent_rows
            while True:
                n_links = _broadcast_into(
                    t, content, radio_on, self.sending, self.sent, near.src, near.dst, near.dist, self.n_robots,
                    self.config.range, self.config.reference_strength, rows.header, rows.body,
                )
                if n_links >= 0:
                    break
                rows.grow(-2 * n_links)
            return self._through_the_air(rows.header[:n_links], rows.body[:n_links], rng)
        own = radio_on & self.sending
        links = self._links(near, radio_on)
        if not own.all():
            links = links[own[near.dst[links]]]
        tx, rx = near.dst[links], near.src[links]
        self.sent += own
        header = np.empty((len(links), 5), dtype=np.int64)
        header[:, TX] = tx
        header[:, RX] = rx
        header[:, ORIGIN] = tx
        header[:, SEQ] = t
        header[:, HOPS] = 0
        body = np.empty((len(links), 1 + self.width))
        body[:, 1:] = content[tx]
        body[:, STRENGTH] = self.config.reference_strength / near.dist[links] ** 2
        return self._through_the_air(header, body, rng)

    def _relay(
        self,
        header: np.ndarray,
        body: np.ndarray,
        radio_on: np.ndarray,
        near: Neighbours,
        rng: np.random.Generator,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Relays rebroadcast what they just accepted, one hop more."""
        if compiled.ENABLED:
            out_header, out_body = _relay_compiled(
                header, body, self.relay, self.config.hop_limit, self.sent, near.src, near.dst, near.dist, radio_on,
                self.n_robots, self.config.range, self.config.reference_strength,
            )
            return self._through_the_air(out_header, out_body, rng)
        rx = header[:, RX]
        again = self.relay[rx] & (header[:, HOPS] < self.config.hop_limit)
        header, body = header[again], body[again]
        self.sent += np.bincount(header[:, RX], minlength=self.n_robots)
        links = self._links(near, radio_on)
        link_src = near.src[links]
        owner, member = ragged_members(np.bincount(link_src, minlength=self.n_robots), header[:, RX])
        link = links[member]
        out_header = header[owner]
        out_header[:, TX] = near.src[link]
        out_header[:, RX] = near.dst[link]
        out_header[:, HOPS] += 1
        out_body = body[owner]
        out_body[:, STRENGTH] = self.config.reference_strength / near.dist[link] ** 2
        return self._through_the_air(out_header, out_body, rng)

    def _through_the_air(
        self, header: np.ndarray, body: np.ndarray, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        """Apply loss, then the noise to the noiseless strength (``reference_strength / r**2``) of each copy."""
        cfg = self.config
        extra = bool(np.count_nonzero(self.extra_loss))
        if cfg.loss > 0.0 or extra:
            loss = 1.0 - (1.0 - cfg.loss) * (1.0 - self.extra_loss[header[:, TX]]) if extra else cfg.loss
            kept = rng.random(len(header)) >= loss
            header, body = header[kept], body[kept]
        if cfg.strength_noise > 0.0:
            draws = rng.standard_normal(len(body))
            if compiled.ENABLED and compiled.LIBM_MATH:
                _strength_noise_into(body, draws, cfg.strength_noise)
            else:
                body[:, STRENGTH] *= np.exp(cfg.strength_noise * draws)
        return header, body


@numba.njit(cache=True)
def _strength_noise_into(body: np.ndarray, draws: np.ndarray, noise: float) -> None:
    """The strength noise of :meth:`Radio._through_the_air` in one loop, where ``compiled.LIBM_MATH`` lets
    ``exp`` into kernels: each copy's strength times ``exp(noise * draw)``, rounded as numpy rounds it."""
    for k in range(body.shape[0]):
        body[k, STRENGTH] *= math.exp(noise * draws[k])


@numba.njit(cache=True)
def _deliver_into(
    header: np.ndarray,
    body: np.ndarray,
    radio_on: np.ndarray,
    relayed: bool,
    capacity: int,
    reference_strength: float,
    dropped: np.ndarray,
    delivered: np.ndarray,
    relayed_count: np.ndarray,
    last_seen: np.ndarray,
    valid: np.ndarray,
    inbox_header: np.ndarray,
    inbox_body: np.ndarray,
    inbox_d_signal: np.ndarray,
    out_header: np.ndarray,
    out_body: np.ndarray,
    out_slot: np.ndarray,
    d_signal: np.ndarray,
) -> int:
    """``Radio._deliver`` and ``Inbox.fill`` for a batch grouped by receiver (without relayed copies, or
    after :func:`_fresh_newest_unique_compiled`), as two loops over packets: the counters, ``last_seen``
    and the inbox arrays are updated in place, and the accepted rows, their slots and signal distances
    are written to the first rows of ``out_header``, ``out_body``, ``out_slot`` and ``d_signal``.
    Returns how many were accepted; when they do not fit those arrays, minus that number, before
    anything is changed. With ``relayed``, ``last_seen`` keeps the newest sequence number of each
    origin (numpy's ``maximum.at``) and the copies that came through a relay are counted in
    ``relayed_count``; without, every accepted packet is from its origin's last step, so plain
    assignment does."""
    n_packets, n_robots = header.shape[0], radio_on.shape[0]
    filled = np.zeros(n_robots, dtype=np.int64)
    slot = np.full(n_packets, -1, dtype=np.int64)
    n_kept = 0
    for p in range(n_packets):
        receiver = header[p, RX]
        if radio_on[receiver]:
            if filled[receiver] < capacity:
                slot[p] = filled[receiver]
                n_kept += 1
            filled[receiver] += 1
    if n_kept > out_header.shape[0]:
        return -n_kept
    for receiver in range(n_robots):
        delivered[receiver] += min(filled[receiver], capacity)
        dropped[receiver] += max(filled[receiver] - capacity, 0)
    valid[:] = False
    q = 0
    for p in range(n_packets):
        s = slot[p]
        if s < 0:
            continue
        receiver, origin = header[p, RX], header[p, ORIGIN]
        for c in range(header.shape[1]):
            out_header[q, c] = inbox_header[receiver, s, c] = header[p, c]
        for c in range(body.shape[1]):
            out_body[q, c] = inbox_body[receiver, s, c] = body[p, c]
        if relayed:
            last_seen[receiver, origin] = max(last_seen[receiver, origin], header[p, SEQ])
            relayed_count[receiver] += header[p, HOPS] > 0
        else:
            last_seen[receiver, origin] = header[p, SEQ]
        out_slot[q] = s
        d_signal[q] = inbox_d_signal[receiver, s] = np.sqrt(reference_strength / body[p, STRENGTH])
        valid[receiver, s] = True
        q += 1
    return n_kept


@numba.njit(inline="always")
def _same_packet(header: np.ndarray, p: int, q: int) -> bool:
    """Whether rows ``p`` and ``q`` are copies of one packet to one receiver (receiver, origin and seq)."""
    return (
        header[p, RX] == header[q, RX] and header[p, ORIGIN] == header[q, ORIGIN] and header[p, SEQ] == header[q, SEQ]
    )


@numba.njit(cache=True)
def _fresh_newest_unique_compiled(
    header: np.ndarray, body: np.ndarray, radio_on: np.ndarray, last_seen: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """``Radio._deliver``'s filter of a batch with relayed copies, then ``Radio._newest_unique``: the copies
    to a listening robot, not of its own packets, newer than what it accepted last from their origin; of
    those, one copy (fewest hops, the first of equals) per (receiver, origin, seq), grouped by receiver,
    newest first, then by fewest hops and by origin."""
    n = header.shape[0]
    fresh = np.empty(n, dtype=np.bool_)
    for p in range(n):
        rx, origin = header[p, RX], header[p, ORIGIN]
        fresh[p] = radio_on[rx] and origin != rx and header[p, SEQ] > last_seen[rx, origin]
    rows = np.flatnonzero(fresh)
    keys = np.empty((4, rows.shape[0]), dtype=np.int64)
    for k in range(rows.shape[0]):
        p = rows[k]
        keys[0, k], keys[1, k] = header[p, HOPS], -header[p, SEQ]
        keys[2, k], keys[3, k] = header[p, ORIGIN], header[p, RX]
    order = rows[compiled.lexsort(keys)]
    unique = np.empty(order.shape[0], dtype=np.int64)
    m = 0
    for k in range(order.shape[0]):
        p = order[k]
        if m and _same_packet(header, p, unique[m - 1]):
            continue
        unique[m] = p
        m += 1
    unique = unique[:m]
    keys = np.empty((4, m), dtype=np.int64)
    for k in range(m):
        p = unique[k]
        keys[0, k], keys[1, k] = header[p, ORIGIN], header[p, HOPS]
        keys[2, k], keys[3, k] = -header[p, SEQ], header[p, RX]
    kept = unique[compiled.lexsort(keys)]
    out_header = np.empty((m, header.shape[1]), dtype=header.dtype)
    out_body = np.empty((m, body.shape[1]))
    for k in range(m):
        out_header[k] = header[kept[k]]
        out_body[k] = body[kept[k]]
    return out_header, out_body


@numba.njit(cache=True)
def _relay_compiled(
    header: np.ndarray,
    body: np.ndarray,
    relay: np.ndarray,
    hop_limit: int,
    sent: np.ndarray,
    src: np.ndarray,
    dst: np.ndarray,
    dist: np.ndarray,
    radio_on: np.ndarray,
    n_robots: int,
    radio_range: float,
    reference_strength: float,
) -> tuple[np.ndarray, np.ndarray]:
    """``Radio._relay`` before the air: each packet a relay just accepted with hops to spare goes out once
    per link from it (the pairs within range between two robots with their radio on, in pair order, so
    grouped by relay), one hop more and with the link's noiseless strength; ``sent`` counts each packet
    a relay rebroadcasts."""
    n_pairs = src.shape[0]
    first = np.zeros(n_robots + 1, dtype=np.int64)
    links = np.empty(n_pairs, dtype=np.int64)
    n_links = 0
    for p in range(n_pairs):
        a, b = src[p], dst[p]
        if a < n_robots and b < n_robots and dist[p] <= radio_range and radio_on[a] and radio_on[b]:
            links[n_links] = p
            n_links += 1
            first[a + 1] += 1
    for robot in range(n_robots):
        first[robot + 1] += first[robot]
    total = 0
    for q in range(header.shape[0]):
        relay_robot = header[q, RX]
        if relay[relay_robot] and header[q, HOPS] < hop_limit:
            sent[relay_robot] += 1
            total += first[relay_robot + 1] - first[relay_robot]
    out_header = np.empty((total, header.shape[1]), dtype=header.dtype)
    out_body = np.empty((total, body.shape[1]))
    k = 0
    for q in range(header.shape[0]):
        relay_robot = header[q, RX]
        if not (relay[relay_robot] and header[q, HOPS] < hop_limit):
            continue
        for j in range(first[relay_robot], first[relay_robot + 1]):
            p = links[j]
            out_header[k] = header[q]
            out_header[k, TX], out_header[k, RX], out_header[k, HOPS] = src[p], dst[p], header[q, HOPS] + 1
            out_body[k] = body[q]
            out_body[k, STRENGTH] = reference_strength / dist[p] ** 2
            k += 1
    return out_header, out_body


@numba.njit(cache=True)
def _broadcast_into(
    t: int,
    content: np.ndarray,
    radio_on: np.ndarray,
    sending: np.ndarray,
    sent: np.ndarray,
    src: np.ndarray,
    dst: np.ndarray,
    dist: np.ndarray,
    n_robots: int,
    radio_range: float,
    reference_strength: float,
    header: np.ndarray,
    body: np.ndarray,
) -> int:
    """``Radio._broadcast`` before the air: counts each robot that sends (on and ``sending``) in ``sent``,
    and writes one packet row per link from a sending robot to a listening one in range to the first
    rows of ``header`` and ``body``, in the order of the pairs (so grouped by receiver), strength column
    holding the noiseless strength. Returns how many rows it wrote; when they do not fit, minus that
    number, before anything is changed."""
    own = np.empty(n_robots, dtype=np.bool_)
    for i in range(n_robots):
        own[i] = radio_on[i] and sending[i]
    n_pairs = src.shape[0]
    link = np.zeros(n_pairs, dtype=np.bool_)
    for p in range(n_pairs):
        receiver, sender = src[p], dst[p]
        link[p] = (
            receiver < n_robots and sender < n_robots and dist[p] <= radio_range
            and radio_on[receiver] and radio_on[sender] and own[sender]
        )
    links = np.flatnonzero(link)
    if links.shape[0] > header.shape[0]:
        return -links.shape[0]
    for i in range(n_robots):
        sent[i] += own[i]
    for q in range(links.shape[0]):
        p = links[q]
        sender = dst[p]
        header[q, TX] = sender
        header[q, RX] = src[p]
        header[q, ORIGIN] = sender
        header[q, SEQ] = t
        header[q, HOPS] = 0
        body[q, STRENGTH] = reference_strength / dist[p] ** 2
        body[q, 1:] = content[sender]
    return links.shape[0]
