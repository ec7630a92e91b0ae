"""The thesis's pair transporter for the 5 m arena (6.1-6.2, Fig. 6.1-6.3), vectorised over robots.

A container is too heavy for one e-puck (its floor friction exceeds one
robot's traction limit, see ``swarm_env/tasks/transport.py``), so robots
move it in pairs:

1. **finder**: a wandering robot that sees an unclaimed container
   approaches it, goes round to its pushing slot behind the container on
   the line to the loading circle (or to the collection circle, for a
   container found inside the loading circle or just outside the
   collection circle, which has been loaded), and waits there
   broadcasting a help request with the container's position and the goal;
2. **partner**: a wandering robot that hears a help request (within radio
   range) announces itself, goes to the second slot beside the finder and
   says when it is ready; the finder takes the lowest-numbered partner it
   hears. The partner takes the finder's goal (loading or collection
   circle) from the goal point in the request;
3. **push**: when both are ready they push together towards the goal,
   sharing over the radio how far each is from its slot; the pair slows
   down when either lags and regroups when one falls too far behind; a
   pair whose container has stalled short of its goal moves to another
   lane (a sideways shift of its goal point) and pushes on along it;
4. at the loading circle they sweep the container round, turning the push
   line at ``LINE_TURN_RATE`` (fast enough that the sweep stays inside the
   circle), towards the collection circle and carry on; a pair that
   regroups keeps its push line and resumes the sweep;
5. in the collection circle (deep enough, or as deep as earlier containers
   let them) they back off and wander again.

The thesis places the partner "at the front side" of the container; two
robots cannot push one cylinder from opposite sides, so here the partner
takes the slot beside the finder, both behind the container.

A finder that waits ``WAIT_TIMEOUT`` seconds without a partner gives up and
wanders, leaving that container alone for a while; otherwise a swarm whose
robots all wait at different containers would deadlock. For the same reason
a finder that cannot reach its container gives up after
``APPROACH_TIMEOUT``, and a robot whose peer is heard saying it pairs with
no one, or with someone else, lets it go (a waiting finder opens its slot
to another partner).
"""

from __future__ import annotations

import numpy as np

from swarm_env import compiled
from swarm_env.agents import messages
from swarm_env.agents import transporter_kernels as kernels
from swarm_env.agents.base import Command, KernelStep, Knowledge, Policy, glimpse_columns
from swarm_env.agents.perception import (
    Glimpse,
    Senses,
    circle_to,
    column_pair,
    heading_error,
    heading_error_into,
    perceive,
    steer_to,
    wheels,
)
from swarm_env.agents.transporter_rules import (
    ALIGN,
    ALIGN_TIMEOUT,
    APPROACH,
    APPROACH_TIMEOUT,
    ARRIVE_DEPTH,
    AVOID_FOR,
    BACK_OFF,
    BACK_OFF_TIME,
    CARRY_UNSEEN,
    CARRYING,
    COLLECTED_WITHIN,
    CONTACT_SLACK,
    DETOUR_ANGLE,
    DETOUR_CLEARANCE,
    DETOUR_TIME,
    FAR_SIDE,
    FINDING,
    INSIDE_DEPTH,
    JOIN,
    JOIN_TIMEOUT,
    LAG_REGROUP,
    LAG_SLOW,
    LANES,
    LATERAL_GAIN,
    LEFT_NEAR_COLLECTION,
    LINE_TURN_RATE,
    LOST_AFTER,
    PAIRING,
    PARTNERED,
    PEER_SILENT,
    PLACING,
    PUSH,
    PUSH_BLIND,
    PUSH_SPEED,
    REGROUP,
    REGROUP_TIMEOUT,
    REROUTE_AFTER,
    SAME_OBJECT,
    SIGHTING,
    STALL_PROGRESS,
    STALL_TIME,
    STARTING,
    TO_COLLECTION,
    TO_LOADING,
    WAIT,
    WAIT_TIMEOUT,
    WANDER,
    PairGeometry,
    PairMemory,
)
from swarm_env.agents.wander import BraitenbergWander
from swarm_env.radio import Inbox
from swarm_env.robot.epuck import IR_FRONT, IR_TOUCH

_SAID = slice(messages.X, messages.DETOUR + 1)
"""The payload columns a finder or partner fills: x, y, tx, ty, peer, ready, lag, seen and lane."""


def _front_contact(ir: np.ndarray) -> np.ndarray:
    """Whether each robot's front IR sensors are touching something."""
    return ir[:, IR_FRONT].max(axis=1) > IR_TOUCH


def _next_lane(lanes: np.ndarray) -> np.ndarray:
    """The entry of ``LANES`` after each of ``lanes`` (which may be a broadcast value), wrapping round."""
    current = np.abs(LANES[None, :] - lanes[:, None]).argmin(axis=1)
    return LANES[(current + 1) % len(LANES)]


class PairTransporter(KernelStep):
    """Scripted pair transporters; ``wander`` is the replaceable wander slot."""

    def __init__(self, wander: Policy | None = None) -> None:
        self.wander = wander

    def reset(self, knowledge: Knowledge, rng: np.random.Generator) -> None:
        messages.check_payload_size(knowledge.payload_size)
        k = self.k = knowledge
        n = k.n_robots
        if self.wander is None:
            self.wander = BraitenbergWander.of(k)
        loading, collection = k.zones["loading"], k.zones["collection"]
        self.goals = np.array([loading.center, collection.center], dtype=float)
        self.loading_radius = loading.radius
        self.collection = np.array(collection.center, dtype=float)
        self.collection_radius = collection.radius
        self.reach = k.object_radius + k.robot_radius
        self.side_offset = k.robot_radius + 0.004
        self.behind = np.sqrt((self.reach + 0.01) ** 2 - self.side_offset**2)
        self.ids = np.arange(n)
        self.state = np.full(n, WANDER)
        self.clock = np.zeros(n)
        self.unseen = np.zeros(n)
        self.peer_silent = np.zeros(n)
        self.target = np.zeros((n, 2))
        self.last_gps = np.zeros((n, 2))
        self.sees = np.zeros(n, dtype=bool)
        self.pair_blind = np.zeros(n)
        self.pair_unseen = np.zeros(n)
        self.phase = np.zeros(n, dtype=int)
        self.peer = np.full(n, -1)
        self.side = np.zeros(n)
        self.ready = np.zeros(n, dtype=bool)
        self.lag = np.zeros(n)
        self.line_angle = np.zeros(n)
        self.lane = np.zeros(n)
        self.best_distance = np.zeros(n)
        self.stalled = np.zeros(n)
        self.avoid = np.full((n, 2), -10.0)
        self.avoid_until = np.zeros(n)
        self.detour = np.full(n, DETOUR_ANGLE)
        """The side of each finder's next detour (the sign flips at each one)."""
        self.detour_until = np.zeros(n)
        self.line_offset = np.zeros(n)
        """The angle by which each pushing robot's line is turned off its goal: the finder's detour, which
        its partner follows from the finder's broadcast."""
        self.time = 0.0
        self._scratch = (
            np.empty(n, dtype=np.intp), np.empty(n, dtype=bool), np.empty((n, 2)), np.empty((n, 2)),
            np.empty((n, 2)), np.empty(n), np.empty(n), np.empty((n, 2)), np.empty(n, dtype=bool), np.empty(n),
        )  # fmt: skip
        """What the kernels hand each other within one step (the peer's inbox slot and whether it was
        heard, the goal, the towards and aim vectors, the errors, the lateral offset, the waypoint
        vector, whether at the point): allocated once, since every act overwrites them."""
        self.relayed_answers = 0
        """Help requests answered that the partner heard only through a relay (a bridging robot, 8.1)."""
        self._columns = glimpse_columns(knowledge)
        self._geometry = tuple(PairGeometry(
            self.goals, self.collection, self.loading_radius, self.collection_radius, k.object_radius, self.reach,
            self.behind, self.side_offset,
        ))  # fmt: skip

    def _memory(self) -> tuple[np.ndarray, ...]:
        """The step-to-step arrays as one record, for the kernels (which change them in place); a plain
        tuple, which numba takes faster than a named one."""
        return tuple(PairMemory(
            self.state, self.clock, self.unseen, self.peer_silent, self.target, self.last_gps, self.sees,
            self.pair_blind, self.pair_unseen, self.phase, self.peer, self.side, self.ready, self.lag, self.lane,
            self.best_distance, self.stalled, self.avoid, self.avoid_until, self.detour, self.detour_until,
            self.line_offset, self.line_angle,
        ))  # fmt: skip

    def stats(self) -> dict[str, int]:
        """Counters for the episode's run row: how often a relay found a finder its partner."""
        return {"relayed_help_answered": self.relayed_answers}

    # -- helpers ------------------------------------------------------------

    def _enter(self, mask: np.ndarray, state: int) -> None:
        if not np.count_nonzero(mask):
            return
        self.state[mask] = state
        self.clock[mask] = 0.0
        self.ready[mask] = False

    def _give_up(self, mask: np.ndarray, avoid: bool) -> None:
        if not np.count_nonzero(mask):
            return
        if avoid:
            self.avoid[mask] = self.target[mask]
            self.avoid_until[mask] = self.time + AVOID_FOR
        self.peer[mask] = -1
        self._enter(mask, WANDER)

    def _set_lane(self, mask: np.ndarray, lanes: np.ndarray) -> None:
        """Move the masked robots to ``lanes`` (one per robot, read where masked) and restart their stall watch.

        A stalled finder moves its pair to the next lane, so that a container
        held up by others (at the collection circle's near edge, say) is
        pushed in along another line; its partner follows the lane the finder
        broadcasts.
        """
        self.lane[mask] = lanes[mask]
        self.best_distance[mask] = np.inf
        self.stalled[mask] = 0.0

    def _goal_points(self) -> np.ndarray:
        """Each robot's goal point in each zone, (N, 2, 2): the zone's centre shifted by the pair's lane.

        Pairs pick a lane (from the finder's id) so that their paths from
        the loading to the collection circle run side by side instead of all
        along one line, where one stalled container blocks everyone. In the
        collection circle the goal is on the far side, so the circle fills
        from the back and early containers do not block the way in.
        """
        points = np.repeat(self.goals[None, :, :], len(self.lane), axis=0)
        points[:, :, 0] += self.lane[:, None]
        points[:, TO_COLLECTION, 1] += FAR_SIDE
        return points

    def _phase_towards(self, goal: np.ndarray) -> np.ndarray:
        """The phase of each broadcast goal point (M, 2): towards the zone whose centre it is nearer.

        A partner takes its finder's phase from the goal the finder
        broadcasts: a container found just outside the collection circle
        goes straight there (``LEFT_NEAR_COLLECTION``), and a partner that
        assumed the loading circle pushed along another line than its
        finder, so the pair never moved it (14 robots seed 8).
        """
        to_zone = np.hypot(*(goal[:, None, :] - self.goals[None, :, :]).transpose(2, 0, 1))
        return np.where(to_zone[:, TO_COLLECTION] < to_zone[:, TO_LOADING], TO_COLLECTION, TO_LOADING)

    def _slots(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Each robot's pushing slot, push line and goal point for its container.

        While pushing, the line turns towards the goal at most
        ``LINE_TURN_RATE``, so that at the loading circle a pair sweeps the
        container round towards the collection circle instead of stopping
        to regroup in what is usually a crowded place. A regrouping pair
        keeps its push line, so that pushing resumes the sweep: snapping the
        line to the goal let a pair that turned for collection at the
        circle's edge and then regrouped push its container straight to
        collection, never loaded (12 robots seed 4, on an earlier version).
        """
        goal = self._goal_points()[np.arange(len(self.phase)), self.phase]
        towards = goal - self.target
        wanted = np.arctan2(towards[:, 1], towards[:, 0]) + self.line_offset
        error = heading_error(self.line_angle, wanted)
        step = error.clip(-LINE_TURN_RATE * self.k.dt, LINE_TURN_RATE * self.k.dt)
        turned = np.where((self.state == REGROUP) & (self.line_offset == 0.0), self.line_angle, wanted)
        self.line_angle = np.where(self.state == PUSH, self.line_angle + step, turned)
        line = column_pair(np.cos(self.line_angle), np.sin(self.line_angle))
        perpendicular = column_pair(line[:, 1], -line[:, 0])
        slot = self.target - line * self.behind + perpendicular * (self.side * self.side_offset)[:, None]
        return slot, line, goal

    # -- one step -------------------------------------------------------------

    def wandering(self) -> np.ndarray:
        """Which robots are in the wander slot (their wheels come from ``wander`` this step), (N,) bool."""
        return self.state == WANDER

    def act(self, obs: np.ndarray, inbox: Inbox) -> Command:
        k = self.k
        self.time += k.dt
        if compiled.ENABLED:
            return self._act_compiled(obs, inbox)
        s, heard, seen_at = perceive(obs, inbox, k)
        self.clock += k.dt
        self.unseen = np.where(s.blob_seen, 0.0, self.unseen + k.dt)
        near_target = s.blob_seen & (np.hypot(*(seen_at - self.target).T) < SAME_OBJECT)

        peer = heard.latest_from(self.peer)
        peer_msg, peer_heard = peer.payload, peer.heard
        self.peer_silent = np.where(peer_heard, 0.0, self.peer_silent + k.dt)
        touching = _front_contact(s.ir) | (peer_heard & _front_contact(peer.ir))

        self._update_target(s, near_target, touching, seen_at, peer_msg, peer_heard)
        self._wanderers(s, heard, seen_at)
        self._finders(s, heard)
        self._partners(peer_msg, peer_heard, heard)
        self._pairs(peer_msg, peer_heard)
        return self._command(obs, s, peer)

    def _one_kernel(self, reading: tuple, mail: tuple, out: tuple[np.ndarray, np.ndarray]) -> None:
        """:meth:`act` as ``transporter_kernels.act``, counting the help requests it answered through a relay."""
        self.relayed_answers += kernels.act(reading, mail, self._memory(), self._geometry, self.time, self.k.dt, out)

    def _act_split(self, obs: np.ndarray, inbox: Inbox) -> Command:
        k = self.k
        n = k.n_robots
        g = Glimpse.read(obs, k)
        peer_slot, peer_heard, goal, towards, aim, aim_error, lateral, to_waypoint, at_point, waypoint_error = (
            self._scratch
        )
        content = inbox.content
        self.relayed_answers += kernels.decide(
            tuple(g), messages.mail(inbox), self._memory(), self._geometry, self.time, k.dt, peer_slot, peer_heard,
            goal, towards, aim,
        )  # fmt: skip
        kernels.turn_lines(
            np.arctan2(towards[:, 1], towards[:, 0]), np.arctan2(aim[:, 1], aim[:, 0]), g.heading,
            self.state, self.line_offset, self.line_angle, k.dt, aim_error,
        )  # fmt: skip
        cos_line, sin_line = np.cos(self.line_angle), np.sin(self.line_angle)
        command = self.wander(obs)
        kernels.place(
            g.gps, self.state, self.target, self.side, self.lag, cos_line, sin_line, aim_error,
            np.cos(aim_error), peer_slot, peer_heard, content, self.behind, self.side_offset, self.reach,
            command, lateral, to_waypoint, at_point,
        )  # fmt: skip
        heading_error_into(g.heading, np.arctan2(to_waypoint[:, 1], to_waypoint[:, 0]), waypoint_error)
        payload = messages.empty_payload(n, k.payload_size)
        kernels.finish(
            g.heading, self.state, self.clock, self.ready, self.lag, lateral, np.arctan2(sin_line, cos_line),
            waypoint_error, np.cos(waypoint_error), at_point, peer_slot, peer_heard, content, self.target, goal,
            self.peer, self.side, self.sees, self.lane, self.line_offset, command, payload,
        )  # fmt: skip
        return Command(wheels=command, payload=payload)

    def _update_target(
        self,
        s: Senses,
        near_target: np.ndarray,
        touching: np.ndarray,
        seen_at: np.ndarray,
        peer_msg: np.ndarray,
        peer_heard: np.ndarray,
    ) -> None:
        """Track the container with the camera, and in a pair average with the peer's estimate.

        A pusher that loses sight of the container (it sits near the edge of
        the camera's cone from a pushing slot) but still touches it with its
        front IR sensors assumes it moved as the pusher did. The pair counts
        the container as lost only when neither camera sees it and neither
        robot touches it (``touching`` includes the peer's contact, which the
        pair shares through the IR readings every packet carries), or when
        neither camera has seen it for ``CARRY_UNSEEN`` seconds.
        """
        camera = near_target
        carried = (self.state == PUSH) & ~camera & _front_contact(s.ir)
        self.target[carried] += (s.gps - self.last_gps)[carried]
        self.last_gps = s.gps.copy()
        tracking = SIGHTING[self.state] & camera
        self.target[tracking] = seen_at[tracking]
        peer_sees = peer_heard & (peer_msg[:, messages.SEEN] > 0.5)
        paired = PARTNERED[self.state] & peer_sees
        peer_target = peer_msg[:, [messages.X, messages.Y]]
        both = paired & tracking
        self.target[both] = 0.5 * (self.target[both] + peer_target[both])
        blind = paired & ~tracking
        self.target[blind] = peer_target[blind]
        self.sees = tracking
        in_touch = near_target | touching | peer_sees | (self.state != PUSH)
        self.pair_blind = np.where(in_touch, 0.0, self.pair_blind + self.k.dt)
        in_view = near_target | peer_sees | (self.state != PUSH)
        self.pair_unseen = np.where(in_view, 0.0, self.pair_unseen + self.k.dt)

    def _wanderers(self, s: Senses, heard: messages.Heard, seen_at: np.ndarray) -> None:
        wandering = self.state == WANDER
        requests = heard.of_kind(messages.HELP) & (heard.payload[..., messages.PEER] < 0) & wandering[:, None]
        if np.count_nonzero(requests):
            avoided = np.hypot(
                heard.payload[..., messages.X] - self.avoid[:, None, 0],
                heard.payload[..., messages.Y] - self.avoid[:, None, 1],
            )
            requests &= ~((avoided < SAME_OBJECT) & (self.time < self.avoid_until)[:, None])
        answer = requests.any(axis=1)
        if np.count_nonzero(answer):
            choice = requests.argmax(axis=1)
            rows = np.flatnonzero(answer)
            msg = heard.payload[rows, choice[rows]]
            self.relayed_answers += int(np.count_nonzero(heard.hops[rows, choice[rows]]))
            self.peer[rows] = heard.origin[rows, choice[rows]]
            self.peer_silent[rows] = 0.0
            self.target[rows] = msg[:, [messages.X, messages.Y]]
            self.lane[rows] = msg[:, messages.LANE]
            self.phase[rows] = self._phase_towards(msg[:, [messages.TX, messages.TY]])
            self.side[rows] = 1.0
            self._enter(answer, JOIN)
        claimed = heard.near((messages.HELP, messages.PARTNER), seen_at, SAME_OBJECT).any(axis=1)
        from_collection = np.hypot(*(seen_at - self.collection).T)
        collected = from_collection < self.collection_radius
        near_collection = from_collection < self.collection_radius + LEFT_NEAR_COLLECTION
        loaded = np.hypot(*(seen_at - self.goals[TO_LOADING]).T) < self.loading_radius - ARRIVE_DEPTH
        avoided_blob = (np.hypot(*(seen_at - self.avoid).T) < SAME_OBJECT) & (self.time < self.avoid_until)
        start = (self.state == WANDER) & s.blob_seen & ~claimed & ~collected & ~avoided_blob
        self.target[start] = seen_at[start]
        self.phase[start] = np.where((near_collection | loaded)[start], TO_COLLECTION, TO_LOADING)
        self.lane[start] = LANES[self.ids[start] % len(LANES)]
        self.side[start] = -1.0
        self.peer[start] = -1
        self._enter(start, APPROACH)

    def _finders(self, s: Senses, heard: messages.Heard) -> None:
        finding = FINDING[self.state]
        helped = heard.near((messages.HELP,), self.target, SAME_OBJECT)
        rival = (helped & (heard.origin < self.ids[:, None])).any(axis=1)
        self._give_up(finding & rival, avoid=False)
        self._give_up(finding & (self.unseen > LOST_AFTER) & (self.state != WAIT), avoid=False)
        close = np.hypot(*(self.target - s.gps).T) < self.reach + 0.08
        self._enter((self.state == APPROACH) & close, ALIGN)
        timed_out = ((self.state == ALIGN) & (self.clock > ALIGN_TIMEOUT)) | (
            (self.state == APPROACH) & (self.clock > APPROACH_TIMEOUT)
        )
        self._give_up(timed_out, avoid=True)
        self._give_up((self.state == WAIT) & (self.peer < 0) & (self.clock > WAIT_TIMEOUT), avoid=True)
        offers = (
            heard.of_kind(messages.PARTNER)
            & (heard.payload[..., messages.PEER] == self.ids[:, None])
        )
        waiting = (self.state == WAIT) & (self.peer < 0) & offers.any(axis=1)
        if np.count_nonzero(waiting):
            lowest = np.where(offers, heard.origin, np.iinfo(np.int64).max).min(axis=1)
            self.peer[waiting] = lowest[waiting]
            self.peer_silent[waiting] = 0.0

    def _partners(self, peer_msg: np.ndarray, peer_heard: np.ndarray, heard: messages.Heard) -> None:
        joining = self.state == JOIN
        finder_says = peer_msg[:, messages.PEER]
        taken = peer_heard & (finder_says >= 0) & (finder_says != self.ids)
        rival = (
            heard.of_kind(messages.PARTNER)
            & (heard.payload[..., messages.PEER] == self.peer[:, None])
            & (heard.origin < self.ids[:, None])
        ).any(axis=1)
        self._give_up(joining & (taken | rival | (self.peer_silent > PEER_SILENT)), avoid=True)
        self._give_up((self.state == JOIN) & (self.clock > JOIN_TIMEOUT), avoid=True)

    def _pairs(self, peer_msg: np.ndarray, peer_heard: np.ndarray) -> None:
        paired = PAIRING[self.state] & (self.peer >= 0)
        self._give_up(paired & (self.peer_silent > PEER_SILENT), avoid=False)
        self._drop_deserters(peer_msg, peer_heard)
        peer_ready = peer_heard & (peer_msg[:, messages.READY] > 0.5)
        go = STARTING[self.state] & (self.peer >= 0) & self.ready & peer_ready
        self._enter(go, PUSH)
        lost = (self.pair_blind > PUSH_BLIND) | (self.pair_unseen > CARRY_UNSEEN)
        self._give_up((self.state == PUSH) & lost, avoid=False)
        pushing = self.state == PUSH
        peer_lag = np.where(peer_heard, peer_msg[:, messages.LAG], 0.0)
        self._enter(pushing & (np.maximum(self.lag, peer_lag) > LAG_REGROUP), REGROUP)
        carrying = CARRYING[self.state]
        follows = PARTNERED[self.state] & (self.side > 0) & peer_heard & (peer_msg[:, messages.KIND] == messages.HELP)
        self._set_lane(follows & (peer_msg[:, messages.LANE] != self.lane), peer_msg[:, messages.LANE])
        if np.count_nonzero(follows):
            self.phase[follows] = self._phase_towards(peer_msg[follows][:, [messages.TX, messages.TY]])
        distance = np.hypot(*(self.target[:, None, :] - self._goal_points()).transpose(2, 0, 1))
        to_goal = distance[np.arange(len(self.phase)), self.phase]
        progressing = (to_goal < self.best_distance - STALL_PROGRESS) | (self.time < self.detour_until)
        self.best_distance = np.where(progressing | ~carrying, to_goal, self.best_distance)
        self.stalled = np.where(progressing | ~carrying, 0.0, self.stalled + self.k.dt)
        inside = distance[:, TO_COLLECTION] < self.collection_radius - INSIDE_DEPTH
        blocked_inside = inside & (self.stalled > STALL_TIME)
        delivered = (
            carrying
            & (self.phase == TO_COLLECTION)
            & ((distance[:, TO_COLLECTION] < COLLECTED_WITHIN) | blocked_inside)
        )
        from_loading = np.hypot(*(self.target - self.goals[TO_LOADING]).T)
        loaded = carrying & (self.phase == TO_LOADING) & (from_loading < self.loading_radius - ARRIVE_DEPTH)
        self.phase[loaded] = TO_COLLECTION
        stuck = carrying & (self.side < 0) & ~delivered & (self.stalled > REROUTE_AFTER)
        away = (self.phase == TO_LOADING) & (from_loading > self.loading_radius + DETOUR_CLEARANCE)
        detouring = stuck & away
        if np.count_nonzero(detouring):
            self.detour[detouring] = -self.detour[detouring]
            self.detour_until[detouring] = self.time + DETOUR_TIME
            self.stalled[detouring] = 0.0
        rerouted = stuck & ~away
        if np.count_nonzero(rerouted):
            self._set_lane(rerouted, _next_lane(self.lane))
        finder_offset = np.where(self.time < self.detour_until, self.detour, 0.0)
        partner_offset = np.where(PARTNERED[self.state] & (self.side > 0), self.line_offset, 0.0)
        self.line_offset = np.where(carrying & (self.side < 0), finder_offset, partner_offset)
        self.line_offset[follows] = peer_msg[follows, messages.DETOUR]
        self.avoid[delivered] = self.target[delivered]
        self.avoid_until[delivered] = self.time + AVOID_FOR
        self.peer[delivered] = -1
        self._enter(delivered, BACK_OFF)
        self._enter((self.state == BACK_OFF) & (self.clock > BACK_OFF_TIME), WANDER)
        self._give_up((self.state == REGROUP) & (self.clock > REGROUP_TIMEOUT), avoid=False)

    def _drop_deserters(self, peer_msg: np.ndarray, peer_heard: np.ndarray) -> None:
        """Let go of a partner who is heard but no longer pairs with this robot.

        A finder's partner says ``PARTNER`` with the finder's id, and a partner's finder says ``HELP`` with
        the partner's id (or no id yet, before it has taken one). A robot whose peer says otherwise (it gave
        up, delivered, or took another job) is deserted: a waiting finder opens its slot to another
        partner, any other robot gives up. Silence alone is caught by ``PEER_SILENT``; a deserter keeps
        talking, so without this a finder could wait for it for ever.
        """
        paired = PAIRING[self.state] & (self.peer >= 0) & peer_heard
        if not np.count_nonzero(paired):
            return
        says = peer_msg[:, messages.PEER]
        kind = peer_msg[:, messages.KIND]
        finder = self.side < 0
        names_me = np.where(
            finder,
            (kind == messages.PARTNER) & (says == self.ids),
            (kind == messages.HELP) & ((says == self.ids) | (says < 0)),
        )
        deserted = paired & ~names_me
        self.peer[deserted & (self.state == WAIT)] = -1
        self._give_up(deserted & (self.state != WAIT), avoid=False)

    def _command(self, obs: np.ndarray, s: Senses, peer: messages.Packet) -> Command:
        k = self.k
        command = self.wander(obs)
        slot, line, goal = self._slots()
        gps, heading = s.gps, s.heading
        offset = gps - slot
        perpendicular = column_pair(line[:, 1], -line[:, 0])
        lateral = (offset * perpendicular).sum(axis=1)
        spread = ((gps - peer.gps) * perpendicular).sum(axis=1) - 2.0 * self.side * self.side_offset
        lateral = np.where(peer.heard, 0.5 * (lateral + spread), lateral)
        along = (offset * line).sum(axis=1)
        off_slot = np.maximum(-along, 0.0) + np.maximum(along - CONTACT_SLACK, 0.0)
        self.lag = np.hypot(off_slot, lateral)

        approach = self.state == APPROACH
        if np.count_nonzero(approach):
            command[approach] = steer_to(gps[approach], heading[approach], self.target[approach])
        placing = PLACING[self.state]
        if np.count_nonzero(placing):
            placed_command, in_place = circle_to(
                gps[placing],
                heading[placing],
                self.target[placing],
                line[placing],
                slot[placing],
                self.reach,
                tolerance=0.02,
                side=self.side[placing],
            )
            command[placing] = placed_command
            self.ready[placing] = in_place
            hold = np.zeros(len(self.state), dtype=bool)
            hold[placing] = in_place
            command[hold] = 0.0
        self._enter((self.state == ALIGN) & self.ready, WAIT)
        self.ready[self.state == WAIT] = self.lag[self.state == WAIT] < 0.03

        pushing = self.state == PUSH
        if np.count_nonzero(pushing):
            peer_lag = np.where(peer.heard, peer.payload[:, messages.LAG], 0.0)
            worst = np.maximum(self.lag, peer_lag)
            speed = PUSH_SPEED * (1.0 - (worst - LAG_SLOW) / (LAG_REGROUP - LAG_SLOW)).clip(0.0, 1.0)
            desired = np.arctan2(line[:, 1], line[:, 0]) + (LATERAL_GAIN * lateral).clip(-0.4, 0.4)
            turn = 0.8 * heading_error(heading, desired)
            command[pushing] = wheels(speed[pushing], turn[pushing])
        back = self.state == BACK_OFF
        backing = np.count_nonzero(back)
        if backing:
            command[back] = wheels(np.full(backing, -0.5), np.full(backing, 0.4))

        payload = messages.empty_payload(k.n_robots, k.payload_size)
        finder = FINDING[self.state] | (CARRYING[self.state] & (self.side < 0))
        partner = (self.state == JOIN) | (CARRYING[self.state] & (self.side > 0))
        payload[finder, messages.KIND] = messages.HELP
        payload[partner, messages.KIND] = messages.PARTNER
        talking = np.flatnonzero(finder | partner)
        if len(talking):
            pushing = self.state[talking] == PUSH
            said = np.empty((len(talking), _SAID.stop - _SAID.start))
            said[:, 0:2] = self.target[talking]
            said[:, 2:4] = goal[talking]
            said[:, 4] = self.peer[talking]
            said[:, 5] = self.ready[talking] | pushing
            said[:, 6] = np.where(pushing, self.lag[talking], 0.0)
            said[:, 7] = self.sees[talking]
            said[:, 8] = self.lane[talking]
            said[:, 9] = self.line_offset[talking]
            payload[talking, _SAID] = said
        return Command(wheels=command, payload=payload)

