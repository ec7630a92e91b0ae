"""Declarative experiments, run in parallel, written as they go, resumable.

An :class:`Experiment` is a scenario preset x swarm sizes x seeds x
conditions (named config overrides). Each (condition, size, seed) is one
task. Tasks run in worker processes (both cores by default) or on a Ray
cluster, and every finished task is written at once as its own pair of
Parquet files (``runs/`` and ``robots/``) under the output folder, named
by the task's key and renamed into place only when complete. Rerunning an
interrupted experiment skips the keys already on disk, so every row is
there exactly once whatever happened before.

A key names only a task's overrides, so a changed default (a new
confirmation rule for the detector, say) would leave the keys as they were
and let old runs pass for new ones. Each run row therefore carries the
digest of its fully resolved config, and a resume that finds a stored run
whose digest differs from what its task resolves to now (or that has no
digest) stops with an error instead of mixing the two. Code changes that
leave the config alone are not caught this way; ``bench/fingerprint.py``
is for those.
"""

from __future__ import annotations

import csv
import datetime
import hashlib
import json
import os
import time
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow.parquet as pq
from tqdm import tqdm

import swarm_env
from swarm_env import plugins
from swarm_env.config import ScenarioConfig
from swarm_env.errors import ConfigError
from swarm_env.registry import scenario_config
from swarm_env.settings import settings
from swarm_env.train.episode import run_episode
from swarm_env.train.machine import commit, machine

BACKENDS = ("local", "ray")


@dataclass(frozen=True)
class Task:
    """One run of an experiment."""

    experiment: str
    scenario: str
    condition: str
    overrides: dict[str, Any]
    n_robots: int
    seed: int

    @property
    def key(self) -> str:
        """A stable name for this run's result files."""
        spec = json.dumps([self.scenario, self.condition, self.overrides, self.n_robots, self.seed], sort_keys=True)
        digest = hashlib.sha1(spec.encode()).hexdigest()[:10]
        return f"{self.condition}-n{self.n_robots:03d}-s{self.seed:04d}-{digest}"

    def config(self) -> ScenarioConfig:
        """The scenario config this task runs, its overrides applied to the scenario's defaults."""
        return scenario_config(self.scenario, n_robots=self.n_robots, **self.overrides)


def config_digest(config: ScenarioConfig) -> str:
    """A short hash of every setting of a resolved config, defaults included (the seed is not in it), and of
    the bytes of the policy file a slot names, so that a retrained model does not pass for the old one."""
    values = settings(config)
    if config.wander is not None and config.wander.endswith(plugins.POLICY_FILES):
        values["wander_file"] = hashlib.sha1(Path(config.wander).read_bytes()).hexdigest()
    spec = json.dumps(values, sort_keys=True)
    return hashlib.sha1(spec.encode()).hexdigest()[:12]


@dataclass(frozen=True)
class Experiment:
    """A sweep: ``scenario`` (a registered id) x ``sizes`` x ``seeds`` x ``conditions``.

    ``condition_sizes`` gives some conditions their own swarm sizes (the
    thesis compares 10 robots with 3 faults against 7 healthy ones).
    """

    name: str
    scenario: str
    sizes: tuple[int, ...]
    seeds: tuple[int, ...]
    conditions: dict[str, dict[str, Any]] = field(default_factory=lambda: {"no_faults": {}})
    condition_sizes: dict[str, tuple[int, ...]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.sizes:
            raise ConfigError("sizes", self.sizes, "at least one swarm size")
        if not self.seeds:
            raise ConfigError("seeds", self.seeds, "at least one seed")
        for name in self.condition_sizes:
            if name not in self.conditions:
                raise ConfigError("condition_sizes", name, f"one of the conditions {sorted(self.conditions)}")
        for name, overrides in self.conditions.items():
            if "n_robots" in overrides:
                raise ConfigError(f"conditions[{name}]", overrides, "overrides without n_robots (sizes set it)")
            for n in self.sizes_of(name):
                scenario_config(self.scenario, n_robots=n, **overrides)

    def sizes_of(self, condition: str) -> tuple[int, ...]:
        """The swarm sizes a condition runs with."""
        return self.condition_sizes.get(condition, self.sizes)

    def tasks(self) -> Iterator[Task]:
        for condition, overrides in self.conditions.items():
            for n in self.sizes_of(condition):
                for seed in self.seeds:
                    yield Task(self.name, self.scenario, condition, overrides, n, seed)


def run_task(task: Task) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """Run one task; returns its run row and robot rows (picklable, for any backend)."""
    config = task.config()
    labels = {"experiment": task.experiment, "condition": task.condition, "key": task.key,
              "config_digest": config_digest(config)}
    result = run_episode(config, task.seed, labels=labels)
    return result.run, result.robots


class ResultStore:
    """Parquet files of one experiment: ``runs/<key>.parquet`` and ``robots/<key>.parquet``."""

    def __init__(self, folder: Path) -> None:
        self.folder = Path(folder)
        (self.folder / "runs").mkdir(parents=True, exist_ok=True)
        (self.folder / "robots").mkdir(parents=True, exist_ok=True)

    def done(self) -> set[str]:
        """Keys whose results are complete on disk."""
        return {p.stem for p in (self.folder / "runs").glob("*.parquet")}

    def digests(self) -> dict[str, str | None]:
        """Each stored run's config digest by key; ``None`` for runs written before runs carried one."""
        digests: dict[str, str | None] = {}
        for path in (self.folder / "runs").glob("*.parquet"):
            has_digest = "config_digest" in pq.read_schema(path).names
            digests[path.stem] = pq.read_table(path, columns=["config_digest"])[0][0].as_py() if has_digest else None
        return digests

    def write(self, key: str, run: dict[str, Any], robots: list[dict[str, Any]]) -> None:
        """Write one task's rows; the run file goes last, so its presence means the task is complete."""
        self._atomic(pd.DataFrame(robots), self.folder / "robots" / f"{key}.parquet")
        self._atomic(pd.DataFrame([run]), self.folder / "runs" / f"{key}.parquet")

    @staticmethod
    def _atomic(frame: pd.DataFrame, path: Path) -> None:
        partial = path.with_suffix(".partial")
        frame.to_parquet(partial, index=False)
        os.replace(partial, path)

    def runs(self) -> pd.DataFrame:
        return _read_folder(self.folder / "runs")

    def robots(self) -> pd.DataFrame:
        return _read_folder(self.folder / "robots")


def stored_runs(out: Path, experiment: str) -> pd.DataFrame:
    """An experiment's run rows under ``out``, creating nothing (empty when none are stored)."""
    return _read_folder(Path(out) / experiment / "runs")


def _read_folder(folder: Path) -> pd.DataFrame:
    files = sorted(folder.glob("*.parquet"))
    if not files:
        return pd.DataFrame()
    return pd.concat([pd.read_parquet(f) for f in files], ignore_index=True)


def run_experiment(
    experiment: Experiment,
    out: Path,
    backend: str = "local",
    workers: int | None = None,
    ray_address: str | None = None,
    progress: bool = True,
    runner: Callable[[Task], tuple[dict[str, Any], list[dict[str, Any]]]] = run_task,
) -> ResultStore:
    """Run every task not yet on disk under ``out/<experiment.name>``; returns the store."""
    if backend not in BACKENDS:
        raise ConfigError("backend", backend, f"one of {BACKENDS}")
    store = ResultStore(Path(out) / experiment.name)
    check_stored_configs(experiment, store)
    done = store.done()
    todo = [task for task in experiment.tasks() if task.key not in done]
    start = time.perf_counter()
    bar = tqdm(total=len(todo), desc=experiment.name, unit="run", disable=not progress)
    if backend == "ray":
        _run_on_ray(todo, store, bar, ray_address, runner)
    elif (workers or os.cpu_count() or 1) == 1:
        for task in todo:
            store.write(task.key, *runner(task))
            bar.update()
    else:
        with ProcessPoolExecutor(max_workers=workers or os.cpu_count()) as pool:
            futures = {pool.submit(runner, task): task for task in todo}
            for future in as_completed(futures):
                store.write(futures[future].key, *future.result())
                bar.update()
    bar.close()
    log_sweep(store, backend, workers, len(todo), time.perf_counter() - start)
    return store


SWEEP_LOG = "sweeps.csv"
"""Each experiment folder's log: one row per ``run_experiment``, dated and machine-tagged."""


def log_sweep(store: ResultStore, backend: str, workers: int | None, made: int, wall_s: float,
              pool: str = "") -> None:
    """Append to the store's :data:`SWEEP_LOG` when and where this sweep ran, on what code, and what it made;
    ``pool`` names the experiments whose runs shared its workers (and so its wall time), if any."""
    path = store.folder / SWEEP_LOG
    row = {"date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"), "machine": machine(),
           "commit": commit(), "version": swarm_env.__version__, "backend": backend,
           "workers": workers or (os.cpu_count() if backend == "local" else ""), "runs_made": made,
           "runs_on_disk": len(store.done()), "wall_s": round(wall_s, 1), "pool": pool}
    store.folder.mkdir(parents=True, exist_ok=True)
    new = not path.is_file()
    with open(path, "a", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(row))
        if new:
            writer.writeheader()
        writer.writerow(row)


def sweep_log(folder: Path) -> pd.DataFrame:
    """An experiment folder's sweep log (empty when it has none)."""
    path = Path(folder) / SWEEP_LOG
    return pd.read_csv(path) if path.is_file() else pd.DataFrame()


def run_experiments(experiments: list[Experiment], out: Path, workers: int | None = None,
                    progress: bool = True) -> None:
    """Run (or resume) several experiments' tasks through one pool of worker processes, the most costly
    first (the longest caps on the largest swarms), so that no core idles at the
    end of one experiment while another still has runs to make; each run is written to its own
    experiment's store as it finishes, and each experiment logs its sweep. Tasks of different experiments
    with the same config and seed run once, and each store gets the rows (:func:`_twins`)."""
    stores, todo = {}, []
    for experiment in experiments:
        store = ResultStore(Path(out) / experiment.name)
        check_stored_configs(experiment, store)
        stores[experiment.name] = store
        done = store.done()
        todo += [task for task in experiment.tasks() if task.key not in done]
    todo.sort(key=_cost, reverse=True)
    twins = _twins(todo)
    start = time.perf_counter()
    made = dict.fromkeys(stores, 0)
    bar = tqdm(total=len(todo), desc=", ".join(stores), unit="run", disable=not progress)
    with ProcessPoolExecutor(max_workers=workers or os.cpu_count()) as pool:
        futures = {pool.submit(run_task, group[0]): group for group in twins}
        for future in as_completed(futures):
            run, robots = future.result()
            for task in futures[future]:
                stores[task.experiment].write(task.key, *_labelled(run, robots, task))
                made[task.experiment] += 1
                bar.update()
    bar.close()
    wall = time.perf_counter() - start
    for name, store in stores.items():
        log_sweep(store, "local", workers, made[name], wall, pool=" ".join(stores))


def _twins(tasks: list[Task]) -> list[list[Task]]:
    """``tasks`` grouped by config and seed, in the order given: the first of each group runs, and the
    others (another experiment's condition that resolves to the same settings) would repeat its run bit
    for bit, so they take a copy of its rows instead."""
    groups: dict[tuple[str, int], list[Task]] = {}
    for task in tasks:
        groups.setdefault((config_digest(task.config()), task.seed), []).append(task)
    return list(groups.values())


def _labelled(run: dict[str, Any], robots: list[dict[str, Any]],
              task: Task) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """A run's rows under ``task``'s experiment, condition and key."""
    labels = {"experiment": task.experiment, "condition": task.condition, "key": task.key}
    return {**run, **labels}, [{**robot, **labels} for robot in robots]


def _cost(task: Task) -> float:
    """A task's largest compute, for ordering: its cap in simulated seconds times its robots."""
    config = task.config()
    return config.max_time * config.n_robots


def stale_runs(experiment: Experiment, store: ResultStore) -> list[str]:
    """Keys of the experiment's stored runs that cannot be shown to match the config their tasks resolve
    to now: made with other settings, or written before runs carried a digest."""
    stored = store.digests()
    now: dict[tuple[str, int], str] = {}
    stale = []
    for task in experiment.tasks():
        if task.key not in stored:
            continue
        if (task.condition, task.n_robots) not in now:
            now[task.condition, task.n_robots] = config_digest(task.config())
        if stored[task.key] != now[task.condition, task.n_robots]:
            stale.append(task.key)
    return stale


def check_stored_configs(experiment: Experiment, store: ResultStore) -> None:
    """Refuse to resume into a folder whose runs cannot be shown to match the configs the tasks give now."""
    stale = stale_runs(experiment, store)
    if stale:
        raise ConfigError(
            "out", str(store.folder),
            f"a folder whose stored runs match the configs the tasks resolve to now; {len(stale)} "
            f"(e.g. {stale[0]}) were made with other settings (a default or the preset changed since) or "
            "carry no config digest: move them aside or pass another --out",
        )


def _run_on_ray(
    todo: list[Task],
    store: ResultStore,
    bar: tqdm,
    address: str | None,
    runner: Callable[[Task], tuple[dict[str, Any], list[dict[str, Any]]]],
) -> None:
    """Run tasks as Ray remote functions: a local ``ray.init()``, or ``address`` / ``RAY_ADDRESS``."""
    try:
        import ray
    except ImportError as error:
        raise ConfigError("backend", "ray", "installed Ray: pip install -e '.[rllib]' (or ray)") from error
    address = address or os.environ.get("RAY_ADDRESS")
    if not ray.is_initialized():
        ray.init(address=address, ignore_reinit_error=True, log_to_driver=False)
    remote = ray.remote(runner)
    pending = {remote.remote(task): task for task in todo}
    while pending:
        ready, _ = ray.wait(list(pending), num_returns=1)
        for ref in ready:
            task = pending.pop(ref)
            store.write(task.key, *ray.get(ref))
            bar.update()
