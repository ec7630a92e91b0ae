"""The thesis's sweeps, 10 runs per swarm size and condition (seeds 0-9; ``swarm-env experiment NAME
--seeds N`` runs seeds 0 to N-1 instead, fewer for a quick look or more for a sharper test of an ordering).

* ``chapter4``: foraging in the 1.5 m arena (Tables 4.1-4.2).
* ``chapter6``: pairwise transport in the 5 m arena (Tables 6.1-6.2), capped
  at 2 h because the thesis's 4-robot runs took 4,314 s on average.
* ``chapter5``: foraging, 10 robots with 3 GPS faults from t = 0: not shut
  down, shut down, pushed aside; against 10 and 7 healthy robots (Tables
  5.2-5.3, C.1).
* ``chapter7``: transport, 12 robots with 4 or 6 GPS faults at uniform
  random times in [0, 1174 s] (the thesis's mean fault-free 12-robot time,
  7.3): switched off at onset with no detector, as the thesis's shutdown
  baseline (Tables 7.1-7.2), and detected and pushed aside (Tables 7.3-7.4);
  against 12, 8 and 6 healthy robots, which are chapter 6's swarms, as the
  thesis compares against its chapter 6 runs (7.3.1): the same configs, so
  ``swarm-env reproduce`` runs them once for both. ``chapter8``: the same
  faults, detected, with the relay bridge (Tables 8.2-8.3).

Every chapter preset runs the thesis's setting (:data:`THESIS_SETTING`, :data:`THESIS_DETECTOR`): an
ideal GPS, the thesis's constant power draw, its confirmation rule (``detector.confirmation =
"clearing"``: an accuser whose check with a third robot passes is cleared, and its suspect announced)
and the 0.4 m e-puck radio. Shut-down robots brake with their full motor force (``robot.stopped_hold``),
pushed ones only with their motors' detent torque (``robot.unpowered_hold``).

* ``chapter7_detected``: chapter 7's shutdown conditions with the faults
  detected first, by the detector, as the library would run them.
* ``chapter5_detent`` and ``chapter7_detent``: the shutdown conditions with
  shut-down robots held only by the detent torque (``robot.stopped_hold``
  0.2), as if their motors had no power: robots then shove them aside.
* ``chapter5_relayed`` and ``chapter7_relayed``: the conditions with a
  detector, under the library's stricter default rule (``relayed``).
* ``chapter5_arena_radio``: chapter 5's fault conditions with a 2.2 m radio
  that covers the 1.5 m arena.
* ``chapter7_braked`` and ``chapter5_braked``: the fault conditions with
  pushed robots braked at the full motor force as well
  (``robot.unpowered_hold`` 1.0), to test how much the orderings depend on
  how easily a faulty robot is pushed.
* ``detection_clearing``: the healthy, 0.1 m and 0.3 m bias and 1 m noise
  detection runs with the thesis's confirmation rule.
* ``chapter5_witness``, ``chapter7_witness``, ``chapter8_witness``,
  ``detection_witness`` and ``diagnosis_witness``: the fault conditions of
  chapters 5, 7 and 8, and every detection and diagnosis condition, with
  the stricter confirmation rule (``detector.confirmation = "witness"``: the third robot must doubt the
  suspect itself, with no relayed suspicion reports).
* ``chapter5_zone_clear`` and ``chapter7_zone_clear``: the pushed-aside
  conditions of chapters 5 and 7 with faulty robots pushed to wall spots
  0.3 m clear of the task zones (``detector.push_clearance``) instead of
  the nearest wall, compared with the default's shutdown runs.
  ``chapter5_one_push`` and ``chapter7_one_push``: the same conditions with
  pushes that never start again (``detector.push_retries`` 0, where the
  default starts a push that lost its robot again, up to twice, from where
  the mitigator last felt it).
* ``chapter5_removed`` and ``chapter7_removed``: the fault conditions of
  chapters 5 and 7 with every announced robot lifted out of the arena at
  once (``detector.recovery = "remove"``, not in the thesis): the bound on
  what pushing aside can recover, compared with the default's shutdown and
  pushed-aside runs and with the healthy robots that remain.
* ``chapter7_tandem``: chapter 7's pushed-aside conditions with a second
  healthy robot pushing each mitigator from behind (``detector.recovery =
  "tandem"``, not in the thesis), with the default hold and braked
  (``gps4_tandem_braked``...): one e-puck barely moves another that brakes
  with its full motor force, two in a row do. Compared with the shutdown
  and single-pusher runs under the same hold, and with removal.
* ``chapter7_no_track`` and ``chapter8_no_track``: the fault conditions of
  chapters 7 and 8 with the detector's track check off
  (``detector.track_check``): an accuser then
  always needs a second accuser, however the suspect's broadcast position
  jumps. ``chapter5_track_alone``, ``chapter7_track_alone``,
  ``chapter8_track_alone`` and ``detection_track_alone``: the fault
  conditions of chapters 5, 7 and 8, and the healthy, 1 m noise and forged
  detection runs, with the track check's evidence convicting alone
  (``detector.track_alone``, not in the thesis): an accuser that heard the
  suspect's broadcast position jump asks no third robot.
* ``detection``: detector robustness, 100 runs per condition of 10 wandering
  robots with realistic noise on every healthy sensor (GPS sigma 2 cm, 10 %
  strength noise, 5 % packet loss): one robot with a GPS bias of each size,
  the thesis's 1 m noise fault and a forged position from t = 0, a radio
  that goes mute at a random time in [0, 20 s] (a robot mute from the start
  was never heard, so there is no silence to notice); and
  healthy swarms run for 5 min to count false shutdowns.
* ``diagnosis``: one compass, motor or GPS fault among 10 wandering robots at
  a random time in [0, 20 s], 20 runs per mode, for the confusion matrix.
* ``diagnosis_floor``: as ``diagnosis``, with GPS noise faults of 0.1, 0.2
  and 0.3 m, 50 runs each: whether a GPS fault near the detectability floor
  is still named ``gps``.

The detection and diagnosis presets give the radio a range covering the 1.5 m arena (``ARENA_RADIO``)
or the ``detection`` preset's noise: they test the detector, not the thesis's setting.
"""

from __future__ import annotations

from typing import Any

from swarm_env.train.experiment import Experiment
from swarm_env.train.report import Ordering

SEEDS = tuple(range(10))
FAULT_FREE_TRANSPORT_S = 1174.0
"""Thesis 7.3: mean completion time of the fault-free 12-robot transport swarm."""
ARENA_RADIO = {"range": 2.2}
THESIS_POWER_W = 1.105
"""Watts: what every robot of the thesis drew, in every task and whatever it did (energy over time in
each healthy run of appendices B and D: 1.104 W foraging, 1.107 W transport; A.3 found Webots' energy
"linear with the time")."""
THESIS_SETTING: dict[str, Any] = {
    "sensors": {"gps_sigma": 0.0},
    "energy": {"cpu_w": THESIS_POWER_W - 0.2, "radio_w": 0.2, "motor_w_per_wheel": 0.0, "load_w": 0.0},
}
"""What the thesis's Webots runs had that the library's defaults do not: an ideal GPS (3.2.1) and a
constant power draw (:data:`THESIS_POWER_W`). Every chapter preset runs with it."""
THESIS_DETECTOR = {"confirmation": "clearing"}
"""The thesis's confirmation rule (5.2, 9.2): an accuser cleared by a third robot convicts its suspect."""
NOISY = {"sensors": {"gps_sigma": 0.02}, "radio": {"strength_noise": 0.1, "loss": 0.05, "range": 2.2}}


def _gps_noise(count: int, onset: str = "fixed", onset_time: float = 0.0) -> list[dict[str, Any]]:
    return [{"device": "gps", "mode": "noise", "count": count, "onset": onset, "onset_time": onset_time}]


def _one(device: str, mode: str, magnitude: float | None = None, onset_time: float = 20.0) -> list[dict[str, Any]]:
    spec = {"device": device, "mode": mode, "count": 1, "onset": "uniform", "onset_time": onset_time}
    return [spec if magnitude is None else {**spec, "magnitude": magnitude}]


def _foraging(count: int, recovery: str) -> dict[str, Any]:
    return {**THESIS_SETTING, "faults": _gps_noise(count), "detector": {**THESIS_DETECTOR, "recovery": recovery}}


def _transport(count: int, recovery: str) -> dict[str, Any]:
    return {
        **THESIS_SETTING,
        "faults": _gps_noise(count, "uniform", FAULT_FREE_TRANSPORT_S),
        "detector": {**THESIS_DETECTOR, "recovery": recovery},
        "max_time": 7200.0,
    }


def _terminated(count: int) -> dict[str, Any]:
    """Chapter 7's shutdown baseline: each faulty robot switched off at its onset, with no detector."""
    faults = [{**spec, "shutdown_at_onset": True} for spec in _gps_noise(count, "uniform", FAULT_FREE_TRANSPORT_S)]
    return {**THESIS_SETTING, "faults": faults, "max_time": 7200.0}


GPS_BIASES = (0.05, 0.1, 0.15, 0.2, 0.3, 0.5, 1.0)
FLOOR_GPS_NOISE = (0.1, 0.2, 0.3)
"""GPS noise faults near the smallest the detector catches (m: the radius of the disc each fix falls in)."""
DIAGNOSIS_MODES = (
    ("gps", "bias", 0.5), ("gps", "noise", None), ("compass", "bias", None), ("compass", "stuck", None),
    ("motors", "left_stuck", None), ("motors", "right_stuck", None), ("motors", "both_stuck", None),
    ("motors", "gain", None),
)

HEALTHY_TRANSPORT = {**THESIS_SETTING, "max_time": 7200.0}
"""The healthy transport swarms of chapter 6, and chapter 7's fault-free baselines."""

PRESETS: dict[str, Experiment] = {
    "chapter4": Experiment(
        name="chapter4",
        scenario="Foraging-v0",
        sizes=(1, 6, 7, 10, 14, 15, 16, 20),
        seeds=SEEDS,
        conditions={"no_faults": THESIS_SETTING},
    ),
    "chapter6": Experiment(
        name="chapter6",
        scenario="Transport-v0",
        sizes=(4, 6, 8, 10, 12, 14, 16, 20),
        seeds=SEEDS,
        conditions={"no_faults": HEALTHY_TRANSPORT},
    ),
    "chapter5": Experiment(
        name="chapter5",
        scenario="Foraging-v0",
        sizes=(10,),
        seeds=SEEDS,
        conditions={
            "no_faults": {**THESIS_SETTING, "detector": THESIS_DETECTOR},
            "faulty_not_shut_down": _foraging(3, "none"),
            "shut_down": _foraging(3, "shutdown"),
            "pushed_aside": _foraging(3, "push"),
        },
        condition_sizes={"no_faults": (7, 10)},
    ),
    "chapter7": Experiment(
        name="chapter7",
        scenario="Transport-v0",
        sizes=(12,),
        seeds=SEEDS,
        conditions={
            "no_faults": HEALTHY_TRANSPORT,
            "gps4_shut_down": _terminated(4),
            "gps6_shut_down": _terminated(6),
            "gps4_pushed_aside": _transport(4, "push"),
            "gps6_pushed_aside": _transport(6, "push"),
        },
        condition_sizes={"no_faults": (6, 8, 12)},
    ),
    "chapter8": Experiment(
        name="chapter8",
        scenario="Transport-v0",
        sizes=(12,),
        seeds=SEEDS,
        conditions={"gps4_relay_bridge": _transport(4, "bridge"), "gps6_relay_bridge": _transport(6, "bridge")},
    ),
    "detection": Experiment(
        name="detection",
        scenario="Wander-v0",
        sizes=(10,),
        seeds=tuple(range(100)),
        conditions={
            "healthy": {**NOISY, "detector": {}, "max_time": 300.0},
            **{
                f"gps_bias_{m:g}": {**NOISY, "faults": _one("gps", "bias", m, 0.0), "detector": {}, "max_time": 60.0}
                for m in GPS_BIASES
            },
            "gps_noise_1": {**NOISY, "faults": _one("gps", "noise", 1.0, 0.0), "detector": {}, "max_time": 60.0},
            "radio_forge_1": {**NOISY, "faults": _one("radio", "forge", 1.0, 0.0), "detector": {}, "max_time": 60.0},
            "radio_mute": {**NOISY, "faults": _one("radio", "mute", None, 20.0), "detector": {}, "max_time": 60.0},
        },
    ),
    "diagnosis_floor": Experiment(
        name="diagnosis_floor",
        scenario="Wander-v0",
        sizes=(10,),
        seeds=tuple(range(50)),
        conditions={
            f"gps_noise_{m:g}": {"radio": ARENA_RADIO, "faults": _one("gps", "noise", m), "detector": {},
                                 "max_time": 120.0}
            for m in FLOOR_GPS_NOISE
        },
    ),
    "diagnosis": Experiment(
        name="diagnosis",
        scenario="Wander-v0",
        sizes=(10,),
        seeds=tuple(range(20)),
        conditions={
            f"{device}_{mode}": {
                "radio": ARENA_RADIO, "faults": _one(device, mode, magnitude), "detector": {}, "max_time": 120.0
            }
            for device, mode, magnitude in DIAGNOSIS_MODES
        },
    ),
}

CHAPTER5_FAULTS = ("faulty_not_shut_down", "shut_down", "pushed_aside")
CHAPTER7_FAULTS = ("gps4_shut_down", "gps6_shut_down", "gps4_pushed_aside", "gps6_pushed_aside")
CLEARING_DETECTION = ("healthy", "gps_bias_0.1", "gps_bias_0.3", "gps_noise_1")
TRACK_ALONE_DETECTION = ("healthy", "gps_noise_1", "radio_forge_1")
"""The detection conditions ``track_alone`` can change: only the 1 m noise jumps, and the healthy and
forged runs count its false announcements."""
VARIANTS = {
    "braked": {"robot": {"unpowered_hold": 1.0}},
    "detent": {"robot": {"stopped_hold": 0.2}},
    "arena_radio": {"radio": ARENA_RADIO},
    "relayed": {"detector": {"confirmation": "relayed"}},
    "clearing": {"detector": {"confirmation": "clearing"}},
    "witness": {"detector": {"confirmation": "witness"}},
    "zone_clear": {"detector": {"push_clearance": 0.3}},
    "one_push": {"detector": {"push_retries": 0}},
    "no_track": {"detector": {"track_check": False}},
    "track_alone": {"detector": {"track_alone": True}},
}
"""Sensitivity variants of thesis presets: pushed robots braked with the full motor force as well,
shut-down robots held only by their motors' detent torque,
chapter 5's radio given the range of the whole arena, the stricter confirmation rule that needs a
second accuser (the library's default), the thesis's looser confirmation rule (for the detection
preset, which does not use it), confirmation by witnesses alone, without relayed suspicion
reports, faulty robots pushed to wall spots 0.3 m clear of the task zones instead of the nearest
wall, pushes that end the first time they lose the robot, the detector
without its track check, and with the track check's evidence
convicting alone (not in the thesis). Each override merges into the condition's own config
section."""


def _variant(experiment: Experiment, conditions: tuple[str, ...], suffix: str) -> Experiment:
    """``experiment``'s ``conditions`` again, each with ``VARIANTS[suffix]`` merged in, named ``*_suffix``."""
    def merged(overrides: dict[str, Any]) -> dict[str, Any]:
        return {**overrides, **{section: {**overrides.get(section, {}), **values}
                                for section, values in VARIANTS[suffix].items()}}

    chosen = {f"{name}_{suffix}": merged(experiment.conditions[name]) for name in conditions}
    return Experiment(name=f"{experiment.name}_{suffix}", scenario=experiment.scenario, sizes=experiment.sizes,
                      seeds=experiment.seeds, conditions=chosen)


CHAPTER5_STOPPED = ("shut_down", "pushed_aside")
CHAPTER7_PUSHED = ("gps4_pushed_aside", "gps6_pushed_aside")
"""Chapter 7's conditions with a detector: the variants of the detector rerun these."""
CHAPTER7_SHUT = ("gps4_shut_down", "gps6_shut_down")
"""Chapter 7's shutdown baseline, faulty robots switched off at onset with no detector."""
PRESETS["chapter5_braked"] = _variant(PRESETS["chapter5"], CHAPTER5_STOPPED, "braked")
PRESETS["chapter7_braked"] = _variant(PRESETS["chapter7"], CHAPTER7_FAULTS, "braked")
PRESETS["chapter5_detent"] = _variant(PRESETS["chapter5"], ("shut_down",), "detent")
PRESETS["chapter7_detent"] = _variant(PRESETS["chapter7"], CHAPTER7_SHUT, "detent")
PRESETS["chapter5_arena_radio"] = _variant(PRESETS["chapter5"], CHAPTER5_FAULTS, "arena_radio")
PRESETS["chapter5_relayed"] = _variant(PRESETS["chapter5"], CHAPTER5_FAULTS, "relayed")
PRESETS["chapter7_relayed"] = _variant(PRESETS["chapter7"], CHAPTER7_PUSHED, "relayed")
PRESETS["chapter7_detected"] = Experiment(
    name="chapter7_detected", scenario="Transport-v0", sizes=(12,), seeds=SEEDS,
    conditions={f"gps{k}_shut_down_detected": _transport(k, "shutdown") for k in (4, 6)},
)
PRESETS["detection_clearing"] = _variant(PRESETS["detection"], CLEARING_DETECTION, "clearing")
PRESETS["chapter5_zone_clear"] = _variant(PRESETS["chapter5"], ("pushed_aside",), "zone_clear")
PRESETS["chapter7_zone_clear"] = _variant(PRESETS["chapter7"], CHAPTER7_PUSHED, "zone_clear")
PRESETS["chapter5_one_push"] = _variant(PRESETS["chapter5"], ("pushed_aside",), "one_push")
PRESETS["chapter7_one_push"] = _variant(PRESETS["chapter7"], CHAPTER7_PUSHED, "one_push")
PRESETS["chapter5_removed"] = Experiment(
    name="chapter5_removed", scenario="Foraging-v0", sizes=(10,), seeds=SEEDS,
    conditions={"removed": _foraging(3, "remove")},
)
PRESETS["chapter7_removed"] = Experiment(
    name="chapter7_removed", scenario="Transport-v0", sizes=(12,), seeds=SEEDS,
    conditions={f"gps{k}_removed": _transport(k, "remove") for k in (4, 6)},
)
PRESETS["chapter7_tandem"] = Experiment(
    name="chapter7_tandem", scenario="Transport-v0", sizes=(12,), seeds=SEEDS,
    conditions={
        f"gps{k}_tandem{suffix}": {**_transport(k, "tandem"), **hold}
        for k in (4, 6)
        for suffix, hold in (("", {}), ("_braked", VARIANTS["braked"]))
    },
)
PRESETS["chapter7_no_track"] = _variant(PRESETS["chapter7"], CHAPTER7_PUSHED, "no_track")
PRESETS["chapter8_no_track"] = _variant(PRESETS["chapter8"], tuple(PRESETS["chapter8"].conditions), "no_track")
PRESETS["chapter5_track_alone"] = _variant(PRESETS["chapter5"], CHAPTER5_FAULTS, "track_alone")
PRESETS["chapter7_track_alone"] = _variant(PRESETS["chapter7"], CHAPTER7_PUSHED, "track_alone")
PRESETS["chapter8_track_alone"] = _variant(PRESETS["chapter8"], tuple(PRESETS["chapter8"].conditions), "track_alone")
PRESETS["detection_track_alone"] = _variant(PRESETS["detection"], TRACK_ALONE_DETECTION, "track_alone")
PRESETS.update({
    f"{name}_witness": _variant(PRESETS[name], conditions, "witness")
    for name, conditions in (("chapter5", CHAPTER5_FAULTS), ("chapter7", CHAPTER7_PUSHED),
                             ("chapter8", tuple(PRESETS["chapter8"].conditions)),
                             ("detection", tuple(PRESETS["detection"].conditions)),
                             ("diagnosis", tuple(PRESETS["diagnosis"].conditions)))
})

THESIS_TABLES = {"chapter4": "4.1", "chapter6": "6.1"}
"""The thesis's per-robot mean table for each fault-free preset."""
THESIS_REGRESSIONS: dict[str, tuple[str, tuple[tuple[str, int], ...]]] = {
    "chapter4": ("4.4", (("no_faults", 10),)),
    "chapter5": ("5.4", (("no_faults", 10), ("shut_down", 10))),
    "chapter6": ("6.7", (("no_faults", 12),)),
    "chapter7": ("7.3", (("no_faults", 12), ("gps4_shut_down", 12))),
}
"""For each preset the thesis fits lines to: its figure, and the (condition, swarm size) of each panel
row (the healthy swarm, and the one with failures, shut down)."""

THESIS_CONDITIONS: dict[str, dict[str, tuple[str, int]]] = {
    "chapter5": {
        "no_faults": ("no_faults", 0),
        "faulty_not_shut_down": ("faulty_not_shut_down", 3),
        "shut_down": ("shut_down", 3),
        "pushed_aside": ("pushed_aside", 3),
    },
    "chapter7": {
        "no_faults": ("no_faults", 0),
        "gps4_shut_down": ("shut_down", 4),
        "gps6_shut_down": ("shut_down", 6),
        "gps4_pushed_aside": ("pushed_aside", 4),
        "gps6_pushed_aside": ("pushed_aside", 6),
    },
    "chapter8": {"gps4_relay_bridge": ("relay_bridge", 4), "gps6_relay_bridge": ("relay_bridge", 6)},
}
"""For the fault presets: each condition's thesis condition and number of faulty robots (summary.csv)."""
THESIS_CONDITIONS.update({
    f"chapter7_{suffix}": {f"{name}_{suffix}": THESIS_CONDITIONS["chapter7"][name] for name in conditions}
    for suffix, conditions in (
        ("braked", CHAPTER7_FAULTS), ("detent", CHAPTER7_SHUT), ("detected", CHAPTER7_SHUT),
        ("relayed", CHAPTER7_PUSHED), ("witness", CHAPTER7_PUSHED), ("no_track", CHAPTER7_PUSHED),
        ("track_alone", CHAPTER7_PUSHED),
    )
})
THESIS_CONDITIONS.update({
    f"{experiment}_{suffix}": {f"{name}_{suffix}": THESIS_CONDITIONS[experiment][name] for name in conditions}
    for experiment, suffix, conditions in (
        ("chapter5", "witness", CHAPTER5_FAULTS), ("chapter8", "witness", tuple(PRESETS["chapter8"].conditions)),
        ("chapter8", "no_track", tuple(PRESETS["chapter8"].conditions)),
        ("chapter5", "track_alone", CHAPTER5_FAULTS),
        ("chapter8", "track_alone", tuple(PRESETS["chapter8"].conditions)),
        ("chapter5", "braked", CHAPTER5_STOPPED), ("chapter5", "detent", ("shut_down",)),
        ("chapter5", "arena_radio", CHAPTER5_FAULTS), ("chapter5", "relayed", CHAPTER5_FAULTS),
        ("chapter5", "zone_clear", ("pushed_aside",)), ("chapter7", "zone_clear", CHAPTER7_PUSHED),
        ("chapter5", "one_push", ("pushed_aside",)), ("chapter7", "one_push", CHAPTER7_PUSHED),
    )
})

THESIS_ORDERINGS: dict[str, list[Ordering]] = {
    "chapter5": [
        Ordering("3 shut-down faults slow the task (5.2)",
                 ("chapter5", "no_faults", 10), ("chapter5", "shut_down", 10)),
        Ordering("pushing aside beats shutdown (5.3)",
                 ("chapter5", "pushed_aside", 10), ("chapter5", "shut_down", 10)),
    ],
    "chapter7": [
        Ordering("4 shut-down faults slow the task (7.1)",
                 ("chapter7", "no_faults", 12), ("chapter7", "gps4_shut_down", 12)),
        Ordering("6 shut-down faults slow the task (7.2)",
                 ("chapter7", "no_faults", 12), ("chapter7", "gps6_shut_down", 12)),
        Ordering("pushing aside beats shutdown, 4 faults (7.3)",
                 ("chapter7", "gps4_pushed_aside", 12), ("chapter7", "gps4_shut_down", 12)),
        Ordering("pushing aside beats shutdown, 6 faults (7.3)",
                 ("chapter7", "gps6_pushed_aside", 12), ("chapter7", "gps6_shut_down", 12)),
    ],
    "chapter8": [
        Ordering("the bridge beats shutdown, 4 faults (8.2)",
                 ("chapter8", "gps4_relay_bridge", 12), ("chapter7", "gps4_shut_down", 12)),
        Ordering("the bridge beats shutdown, 6 faults (8.2)",
                 ("chapter8", "gps6_relay_bridge", 12), ("chapter7", "gps6_shut_down", 12)),
        Ordering("the bridge is a little slower than pushing aside, 4 faults (8.3)",
                 ("chapter7", "gps4_pushed_aside", 12), ("chapter8", "gps4_relay_bridge", 12)),
        Ordering("the bridge is about as fast as pushing aside, 6 faults (8.3)",
                 ("chapter7", "gps6_pushed_aside", 12), ("chapter8", "gps6_relay_bridge", 12), similar=True),
    ],
}
"""The thesis's orderings of mean completion times, as ``Ordering(claim, faster side, slower side)``
(``similar``: the thesis found the two about as fast); each side is (experiment, condition, swarm
size). The chapter-8 claims compare with the chapter-7 runs, and the chapter-7 faults with chapter 7's
healthy 12 robots: the same runs as chapter 6's 12 robots (the detector, in a healthy swarm, only
watches and draws no random numbers), made by the same preset, so that a sweep extended to more seeds
(``swarm-env experiment chapter7 --seeds 50``) extends its baseline with it."""


def _in_variant(run: tuple[str, str, int], suffix: str) -> tuple[str, str, int]:
    """The variant's run for ``run`` where the variant reruns its condition; otherwise ``run`` itself (the
    healthy baselines, which a variant of how faulty robots are handled leaves alone)."""
    experiment, condition, n = run
    variant = PRESETS.get(f"{experiment}_{suffix}")
    if variant is not None and f"{condition}_{suffix}" in variant.conditions:
        return (f"{experiment}_{suffix}", f"{condition}_{suffix}", n)
    return run


def _variant_orderings(experiment: str, suffix: str) -> list[Ordering]:
    """``THESIS_ORDERINGS[experiment]`` with every side the variant reruns taken from the variant."""
    return [
        Ordering(f"{o.claim}, {suffix}", _in_variant(o.faster, suffix), _in_variant(o.slower, suffix), o.similar)
        for o in THESIS_ORDERINGS[experiment]
    ]


THESIS_ORDERINGS.update({
    f"{experiment}_{suffix}": _variant_orderings(experiment, suffix)
    for experiment, suffix in (("chapter5", "braked"), ("chapter7", "braked"), ("chapter5", "detent"),
                               ("chapter7", "detent"), ("chapter7", "detected"), ("chapter5", "arena_radio"),
                               ("chapter5", "relayed"), ("chapter7", "relayed"), ("chapter7", "witness"),
                               ("chapter8", "witness"), ("chapter7", "no_track"), ("chapter8", "no_track"),
                               ("chapter5", "track_alone"), ("chapter7", "track_alone"), ("chapter8", "track_alone"))
})
THESIS_ORDERINGS.update({
    f"chapter5_{suffix}": [
        Ordering(f"pushing aside beats shutdown (5.3), {suffix}",
                 (f"chapter5_{suffix}", f"pushed_aside_{suffix}", 10), ("chapter5", "shut_down", 10)),
    ]
    for suffix in ("zone_clear", "one_push")
})
THESIS_ORDERINGS.update({
    f"chapter7_{suffix}": [
        Ordering(f"pushing aside beats shutdown, {k} faults (7.3), {suffix}",
                 (f"chapter7_{suffix}", f"gps{k}_pushed_aside_{suffix}", 12), ("chapter7", f"gps{k}_shut_down", 12))
        for k in (4, 6)
    ]
    for suffix in ("zone_clear", "one_push")
})
THESIS_CONDITIONS["chapter5_removed"] = {"removed": ("removed", 3)}
THESIS_CONDITIONS["chapter7_removed"] = {f"gps{k}_removed": ("removed", k) for k in (4, 6)}
"""The thesis has no removed condition: its time columns stay empty for these."""
THESIS_ORDERINGS["chapter5_removed"] = [
    Ordering("removal beats shutdown (not in the thesis)",
             ("chapter5_removed", "removed", 10), ("chapter5", "shut_down", 10)),
    Ordering("removal beats pushing aside (not in the thesis)",
             ("chapter5_removed", "removed", 10), ("chapter5", "pushed_aside", 10)),
    Ordering("7 healthy robots beat 3 removed faults (not in the thesis)",
             ("chapter5", "no_faults", 7), ("chapter5_removed", "removed", 10)),
]
THESIS_ORDERINGS["chapter7_removed"] = [
    ordering
    for k, healthy in ((4, 8), (6, 6))
    for ordering in (
        Ordering(f"removal beats shutdown, {k} faults (not in the thesis)",
                 ("chapter7_removed", f"gps{k}_removed", 12), ("chapter7", f"gps{k}_shut_down", 12)),
        Ordering(f"removal beats pushing aside, {k} faults (not in the thesis)",
                 ("chapter7_removed", f"gps{k}_removed", 12), ("chapter7", f"gps{k}_pushed_aside", 12)),
        Ordering(f"{healthy} healthy robots beat {k} removed faults (not in the thesis)",
                 ("chapter7", "no_faults", healthy), ("chapter7_removed", f"gps{k}_removed", 12)),
        Ordering(f"removal beats braked shutdown, {k} faults (not in the thesis)",
                 ("chapter7_removed", f"gps{k}_removed", 12), ("chapter7_braked", f"gps{k}_shut_down_braked", 12)),
        Ordering(f"removal beats pushing braked robots aside, {k} faults (not in the thesis)",
                 ("chapter7_removed", f"gps{k}_removed", 12),
                 ("chapter7_braked", f"gps{k}_pushed_aside_braked", 12)),
    )
]
"""Removal lifts an announced robot out of the arena at once: the most any pushing aside could gain.
Against shutdown it measures what a shut-down robot costs by being in the way; against pushing aside,
what the push itself costs; against the healthy robots that remain, what the faults cost before they
were caught. A removed robot leaves nothing to hold, so the braked variant's shutdown and pushed-aside
runs are compared with the same removed runs."""
THESIS_CONDITIONS["chapter7_tandem"] = {
    f"gps{k}_tandem{suffix}": ("pushed_aside", k) for k in (4, 6) for suffix in ("", "_braked")
}
THESIS_ORDERINGS["chapter7_tandem"] = [
    ordering
    for k in (4, 6)
    for ordering in (
        Ordering(f"pushing aside in tandem beats shutdown, {k} faults (7.3, in tandem)",
                 ("chapter7_tandem", f"gps{k}_tandem", 12), ("chapter7", f"gps{k}_shut_down", 12)),
        Ordering(f"pushing in tandem beats pushing alone, {k} faults (not in the thesis)",
                 ("chapter7_tandem", f"gps{k}_tandem", 12), ("chapter7", f"gps{k}_pushed_aside", 12)),
        Ordering(f"pushing aside in tandem beats shutdown, {k} faults (7.3, in tandem), braked",
                 ("chapter7_tandem", f"gps{k}_tandem_braked", 12),
                 ("chapter7_braked", f"gps{k}_shut_down_braked", 12)),
        Ordering(f"pushing in tandem beats pushing alone, {k} faults (not in the thesis), braked",
                 ("chapter7_tandem", f"gps{k}_tandem_braked", 12),
                 ("chapter7_braked", f"gps{k}_pushed_aside_braked", 12)),
        Ordering(f"removal beats pushing braked robots aside in tandem, {k} faults (not in the thesis)",
                 ("chapter7_removed", f"gps{k}_removed", 12), ("chapter7_tandem", f"gps{k}_tandem_braked", 12)),
    )
]
"""Pushing aside with a second robot pushing the mitigator from behind (``recovery = "tandem"``, not in
the thesis), with the default hold and braked, against the shutdown and single-pusher runs under the same
hold, and against removal (the most any push can gain)."""
