"""``swarm-env evaluate``: scripted against learned behaviour, on the same seeds, beside the thesis.

Two experiments run through the experiment runner (worker processes or
Ray, Parquet written as runs finish, resumable). Each condition runs with
the thesis's scripted controllers (``scripted``), with the learned wander
in their wander slot (``learned_wander``) and, where faulty robots are
pushed aside, with the learned mitigation in the mitigation slot
(``learned_mitigation``), all on the same seeds:

* ``evaluate_foraging``: 10 foragers, healthy (Table 4.1) and with 3 GPS
  faults from t = 0, detected and shut down (Table 5.2);
* ``evaluate_transport``: 12 pair transporters, healthy (Table 6.1) and
  with 4 GPS faults at uniform times in [0, 1174 s], pushed aside
  (Table 7.3).

For each condition, learned behaviour and metric (task time, distance and
energy per robot, completion) the report gives the scripted and the
learned runs' medians with bootstrap 95 % confidence intervals, the
thesis's mean, the ratio of the medians, the two-sided Mann-Whitney p and
Cliff's delta (the probability that a learned run is higher minus that it
is lower). Box plots and one GIF of each wander go beside it. Every number
comes from the runs on disk.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from scipy.stats import mannwhitneyu

from swarm_env.errors import ConfigError
from swarm_env.train.experiment import Experiment, run_experiment
from swarm_env.train.presets import ARENA_RADIO, FAULT_FREE_TRANSPORT_S
from swarm_env.train.report import markdown, thesis_summary
from swarm_env.train.stats import bootstrap_ci, cliffs_delta

MODELS = Path(__file__).parent / "models"
SHIPPED_WANDER = MODELS / "wander_ppo.npz"
SHIPPED_MITIGATION = MODELS / "mitigation_ppo.npz"
METRICS = {
    "time_s": "task time, s",
    "distance_per_robot_m": "distance per robot, m",
    "energy_per_robot_j": "energy per robot, J",
}
THESIS_COLUMNS = {"time_s": "sim_time_s", "distance_per_robot_m": "distance_m", "energy_per_robot_j": "energy_j"}
BEHAVIOURS = ("scripted", "learned_wander", "learned_mitigation")
LEARNED = BEHAVIOURS[1:]


@dataclass(frozen=True)
class Condition:
    """One evaluated condition: its overrides, and the thesis table and condition it stands beside."""

    name: str
    overrides: dict[str, Any]
    table: str
    thesis_condition: str
    faulty: int

    @property
    def pushes(self) -> bool:
        """Whether faulty robots are pushed aside here, so that the mitigation slot is at work."""
        return self.overrides.get("detector", {}).get("recovery") == "push"

    def variants(self, wander: str, mitigation: str | None) -> dict[str, dict[str, Any]]:
        """This condition's overrides for each behaviour it runs with."""
        found = {"scripted": self.overrides, "learned_wander": {**self.overrides, "wander": wander}}
        if self.pushes and mitigation is not None:
            found["learned_mitigation"] = {**self.overrides,
                                           "detector": {**self.overrides["detector"], "mitigation": mitigation}}
        return found


FORAGING = (
    Condition("no_faults", {}, "4.1", "no_faults", 0),
    Condition("gps3_shut_down", {"radio": ARENA_RADIO, "faults": [
        {"device": "gps", "mode": "noise", "count": 3, "onset": "fixed", "onset_time": 0.0}],
        "detector": {"recovery": "shutdown"}}, "5.2", "shut_down", 3),
)
TRANSPORT = (
    Condition("no_faults", {"max_time": 7200.0}, "6.1", "no_faults", 0),
    Condition("gps4_pushed_aside", {"max_time": 7200.0, "faults": [
        {"device": "gps", "mode": "noise", "count": 4, "onset": "uniform", "onset_time": FAULT_FREE_TRANSPORT_S}],
        "detector": {"recovery": "push"}}, "7.3", "pushed_aside", 4),
)
TASKS = {"foraging": ("Foraging-v0", 10, FORAGING), "transport": ("Transport-v0", 12, TRANSPORT)}


def file_digest(path: Path) -> str:
    """A short hash of a policy file, so that results name the exact model that made them."""
    return hashlib.sha1(Path(path).read_bytes()).hexdigest()[:12]


def _policy(path: Path | None, field: str) -> str | None:
    if path is None:
        return None
    if not Path(path).is_file():
        raise ConfigError(field, str(path), f"an existing .npz or .zip policy (swarm-env train {field})")
    return str(Path(path).resolve())


def experiments(
    wander: Path, seeds: int, tasks: tuple[str, ...] = tuple(TASKS), mitigation: Path | None = None
) -> list[Experiment]:
    """The evaluation's experiments: each task's conditions with each behaviour (``Condition.variants``)."""
    wander_path = _policy(wander, "wander")
    mitigation_path = _policy(mitigation, "mitigation")
    if not (isinstance(seeds, int) and seeds >= 1):
        raise ConfigError("seeds", seeds, "an integer >= 1")
    for task in tasks:
        if task not in TASKS:
            raise ConfigError("tasks", task, f"among {tuple(TASKS)}")
    found = []
    for task in tasks:
        scenario, robots, conditions = TASKS[task]
        variants = {f"{behaviour}-{condition.name}": overrides for condition in conditions
                    for behaviour, overrides in condition.variants(wander_path, mitigation_path).items()}
        found.append(Experiment(f"evaluate_{task}", scenario, (robots,), tuple(range(seeds)), variants))
    return found


def run(
    wander: Path, seeds: int, out: Path, backend: str = "local", workers: int | None = None,
    tasks: tuple[str, ...] = tuple(TASKS), mitigation: Path | None = None,
) -> dict[str, pd.DataFrame]:
    """Run (or resume) the evaluation under ``out``; returns each task's runs of this evaluation's tasks.

    A run's key names its policy files by path, so the folder may also hold runs of the same conditions
    with policies from elsewhere (another clone, another model): those stay on disk and out of the report."""
    runs = {}
    for task, experiment in zip(tasks, experiments(wander, seeds, tasks, mitigation), strict=True):
        found = run_experiment(experiment, out, backend=backend, workers=workers).runs()
        runs[task] = found[found["key"].isin({t.key for t in experiment.tasks()})].reset_index(drop=True)
    return runs


def _thesis_reference(thesis: pd.DataFrame, condition: Condition, robots: int) -> pd.DataFrame:
    return thesis[(thesis["table"] == condition.table) & (thesis["condition"] == condition.thesis_condition)
                  & (thesis["robots"] == robots) & (thesis["scope"] == "per_robot")]


def _sides(runs: pd.DataFrame, condition: Condition) -> dict[str, pd.DataFrame]:
    """The condition's runs of each behaviour found among ``runs``."""
    found = {b: runs[runs["condition"] == f"{b}-{condition.name}"] for b in BEHAVIOURS}
    return {b: side for b, side in found.items() if len(side)}


def compare(task: str, runs: pd.DataFrame, seed: int = 0) -> pd.DataFrame:
    """One row per condition, learned behaviour and metric: the scripted and the learned runs side by side,
    with the thesis's mean for the condition. Each bootstrap draws from a generator seeded with ``seed``, so
    the same runs get the same interval in every row."""
    _, robots, conditions = TASKS[task]
    thesis = thesis_summary()
    rows = []
    for condition in conditions:
        sides = _sides(runs, condition)
        if "scripted" not in sides:
            continue
        reference = _thesis_reference(thesis, condition, robots)
        for behaviour in (b for b in LEARNED if b in sides):
            for metric, label in METRICS.items():
                scripted = sides["scripted"][metric].to_numpy(dtype=float)
                learned = sides[behaviour][metric].to_numpy(dtype=float)
                row: dict[str, Any] = {"condition": condition.name, "learned": behaviour.removeprefix("learned_"),
                                       "metric": label}
                for name, values in (("scripted", scripted), ("learned", learned)):
                    low, high = bootstrap_ci(values, np.random.default_rng(seed))
                    row[f"{name} median"] = round(float(np.median(values)), 2)
                    row[f"{name} 95% CI"] = f"{low:.1f}-{high:.1f}"
                row["thesis mean"] = float(reference[THESIS_COLUMNS[metric]].iloc[0]) if len(reference) else np.nan
                row["learned / scripted"] = round(float(np.median(learned) / np.median(scripted)), 3)
                p = mannwhitneyu(learned, scripted, alternative="two-sided").pvalue
                row["Mann-Whitney p"] = float(f"{p:.3g}")
                row["Cliff's delta"] = round(cliffs_delta(learned, scripted), 3)
                row["runs"] = f"{len(learned)} + {len(scripted)}"
                rows.append(row)
            done = {b: f"{int(sides[b]['completed'].sum())}/{len(sides[b])}" for b in ("scripted", behaviour)}
            rows.append({"condition": condition.name, "learned": behaviour.removeprefix("learned_"),
                         "metric": "completed", "scripted median": done["scripted"], "learned median": done[behaviour]})
    frame = pd.DataFrame(rows)
    return frame.astype(object).where(frame.notna(), "")


def speedups(task: str, runs: pd.DataFrame) -> dict[str, float]:
    """The task time each learned behaviour saves, by ``condition/behaviour``: 1 - learned median / scripted
    median."""
    saved = {}
    for condition in TASKS[task][2]:
        sides = _sides(runs, condition)
        for behaviour in (b for b in LEARNED if b in sides and "scripted" in sides):
            ratio = sides[behaviour]["time_s"].median() / sides["scripted"]["time_s"].median()
            saved[f"{condition.name}/{behaviour.removeprefix('learned_')}"] = float(1.0 - ratio)
    return saved


def box_plots(task: str, runs: pd.DataFrame, path: Path) -> None:
    """Completion times of every behaviour in each condition, with the thesis's mean."""
    from swarm_env.train.plots import Group, draw

    _, robots, conditions = TASKS[task]
    thesis = thesis_summary()
    groups = []
    for condition in conditions:
        reference = _thesis_reference(thesis, condition, robots)
        mean = float(reference["sim_time_s"].iloc[0]) if len(reference) else np.nan
        for behaviour, side in _sides(runs, condition).items():
            groups.append(Group(f"{condition.name.replace('_', ' ')}\n{behaviour.replace('_', ' ')}",
                                side["time_s"].to_numpy(dtype=float), int((~side["completed"]).sum()), mean))
    draw(groups, f"{task}, {robots} robots: scripted against learned behaviour", "condition", path)


def gifs(wander: Path, out: Path, seed: int = 0) -> list[Path]:
    """One GIF of each behaviour: 10 healthy foragers, scripted and learned wander, seed ``seed``."""
    import imageio.v3 as iio

    from swarm_env.registry import scenario_config
    from swarm_env.train.episode import run_episode

    written = []
    every = 8
    for behaviour, policy in (("scripted", None), ("learned_wander", str(Path(wander).resolve()))):
        config = scenario_config("Foraging-v0", n_robots=10, wander=policy)
        result = run_episode(config, seed, frame_every=every)
        path = out / f"foraging_{behaviour}.gif"
        iio.imwrite(path, result.frames, duration=int(1000 * every * config.dt / 4), loop=0)
        written.append(path)
    return written


def report(wander: Path, runs: dict[str, pd.DataFrame], out: Path, mitigation: Path | None = None,
           plots: bool = True) -> Path:
    """Write ``out/evaluate.md`` (and the box plots), from the runs on disk; returns the report's path."""
    policies = [f"wander `{wander}` (sha1 {file_digest(wander)})"]
    if mitigation is not None:
        policies.append(f"mitigation `{mitigation}` (sha1 {file_digest(mitigation)})")
    lines = [
        "# Scripted against learned behaviour",
        "",
        f"Policies: {'; '.join(policies)}. Medians with bootstrap 95 % CIs; Mann-Whitney p two-sided; "
        "Cliff's delta < 0: learned lower. Thesis: its mean over ten runs.",
    ]
    for task, frame in runs.items():
        _, robots, _ = TASKS[task]
        lines += ["", f"## {task.capitalize()}, {robots} robots", "", markdown(compare(task, frame))]
        saved = speedups(task, frame)
        lines += ["", "Task time saved (1 - learned median / scripted median): "
                  + ", ".join(f"{name} {value:+.1%}" for name, value in saved.items()) + "."]
        if plots:
            path = out / f"{task}_times.png"
            box_plots(task, frame, path)
            lines += ["", f"![{task} times]({path.name})"]
    path = out / "evaluate.md"
    path.write_text("\n".join(lines) + "\n")
    return path
