"""``swarm-env train``: an SB3 policy for a behaviour slot, with TensorBoard logs, checkpoints and resume.

A run writes into its output folder:

* ``checkpoints/model_<steps>_steps.zip`` every ``checkpoint_every`` steps
  (SAC also keeps its replay buffer beside the newest one), so a killed run
  started again with the same ``--out`` goes on from the newest checkpoint
  to the same total of steps;
* ``tb/``: TensorBoard logs (``tensorboard --logdir OUT/tb``);
* at the end, ``model.zip`` (SB3), ``policy.npz`` (the deterministic actor
  in numpy, which ``swarm_env.agents.learned`` runs without torch) and ``card.json``
  (what trained it, how long it took).

Hyperparameters come from ``train/configs/<slot>.toml``: an ``[env]`` table
(scenario, arenas) and one table per algorithm of SB3 keyword arguments.
"""

from __future__ import annotations

import json
import re
import time
import tomllib
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from stable_baselines3 import SAC
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback, CallbackList, CheckpointCallback
from stable_baselines3.common.vec_env import VecMonitor
from tqdm import tqdm

from swarm_env.errors import ConfigError
from swarm_env.policy import from_sb3
from swarm_env.train.drill import MitigationVecEnv
from swarm_env.train.machine import machine
from swarm_env.train.masked import MaskedPPO, MaskedReplayBuffer
from swarm_env.train.vec_env import WanderVecEnv

SLOTS = ("wander", "mitigation")
ALGORITHMS: dict[str, type[BaseAlgorithm]] = {"ppo": MaskedPPO, "sac": SAC}
CONFIGS = Path(__file__).parent / "configs"
_CHECKPOINT = re.compile(r"model_(\d+)_steps\.zip$")


@dataclass(frozen=True)
class TrainSpec:
    """What ``swarm-env train`` was asked for."""

    slot: str
    algo: str = "ppo"
    steps: int = 1_000_000
    seed: int = 0
    robots: int = 10
    arenas: int | None = None
    checkpoint_every: int = 100_000

    def __post_init__(self) -> None:
        if self.slot not in SLOTS:
            raise ConfigError("slot", self.slot, f"one of {SLOTS}")
        if self.algo not in ALGORITHMS:
            raise ConfigError("algo", self.algo, f"one of {tuple(ALGORITHMS)}")
        for name, low in (("steps", 1), ("seed", 0), ("robots", 1), ("checkpoint_every", 1)):
            value = getattr(self, name)
            if not (isinstance(value, int) and not isinstance(value, bool) and value >= low):
                raise ConfigError(name, value, f"an integer >= {low}")
        if self.arenas is not None and not (isinstance(self.arenas, int) and self.arenas >= 1):
            raise ConfigError("arenas", self.arenas, "None (the slot's config) or an integer >= 1")


def hyperparameters(slot: str, algo: str, path: Path | None = None) -> tuple[dict[str, Any], dict[str, Any]]:
    """The ``[env]`` table and the algorithm's table of a slot's TOML file."""
    path = path or CONFIGS / f"{slot}.toml"
    with open(path, "rb") as handle:
        tables = tomllib.load(handle)
    if algo not in tables:
        raise ConfigError(f"{path.name} tables", sorted(tables), f"a [{algo}] table")
    return dict(tables.get("env", {})), dict(tables[algo])


def latest_checkpoint(folder: Path) -> Path | None:
    """The checkpoint with the most steps in ``folder`` (``None``: none yet)."""
    found = [(int(m.group(1)), p) for p in folder.glob("model_*_steps.zip") if (m := _CHECKPOINT.search(p.name))]
    return max(found)[1] if found else None


class _Progress(BaseCallback):
    """A progress bar with the samples per second and the mean return of the last 100 slot episodes."""

    def __init__(self, total: int) -> None:
        super().__init__()
        self.total = total
        self.bar: tqdm | None = None

    def _on_training_start(self) -> None:
        self.bar = tqdm(total=self.total, initial=self.num_timesteps, unit="step", dynamic_ncols=True)
        self._start = (time.perf_counter(), self.num_timesteps)

    def _on_step(self) -> bool:
        assert self.bar is not None
        self.bar.update(self.num_timesteps - self.bar.n)
        if self.n_calls % 50 == 0:
            elapsed = time.perf_counter() - self._start[0]
            fps = (self.num_timesteps - self._start[1]) / max(elapsed, 1e-9)
            returns = [info["r"] for info in self.model.ep_info_buffer]
            reward = sum(returns) / len(returns) if returns else float("nan")
            self.bar.set_postfix(fps=f"{fps:.0f}", reward=f"{reward:.3f}")
        return True

    def _on_training_end(self) -> None:
        if self.bar is not None:
            self.bar.close()


class _WallClock(BaseCallback):
    """Writes ``wall.json`` beside the checkpoints each time one is saved: the samples so far and the wall time
    it took to reach them, summed over the runs a killed training was resumed in."""

    def __init__(self, path: Path, every: int, earlier: float) -> None:
        super().__init__()
        self.path = path
        self.every = every
        self.earlier = earlier

    def _on_training_start(self) -> None:
        self._start = time.perf_counter()

    def _on_step(self) -> bool:
        if self.n_calls % self.every == 0:
            wall = self.earlier + time.perf_counter() - self._start
            self.path.write_text(json.dumps({"timesteps": self.num_timesteps, "wall_s": wall}) + "\n")
        return True


def _wall_before(checkpoints: Path, steps: int) -> float:
    """The wall time a resumed run's newest checkpoint took to reach (0 when it was not recorded)."""
    path = checkpoints / "wall.json"
    if not path.is_file():
        return 0.0
    recorded = json.loads(path.read_text())
    return float(recorded["wall_s"]) if recorded["timesteps"] == steps else 0.0


def make_env(spec: TrainSpec, env_table: dict[str, Any]) -> VecMonitor:
    """The slot's VecEnv under ``VecMonitor``: every robot of the wander slot's arenas, or one push-aside
    drill per arena for the mitigation slot (two robots each, so ``robots`` does not apply)."""
    arenas = spec.arenas or int(env_table.get("arenas", 1))
    if spec.slot == "mitigation":
        scenario = str(env_table.get("scenario", "Transport-v0"))
        return VecMonitor(MitigationVecEnv(scenario, arenas=arenas, seed=spec.seed))
    scenario = str(env_table.get("scenario", "Foraging-v0"))
    return VecMonitor(WanderVecEnv(scenario, arenas=arenas, seed=spec.seed, n_robots=spec.robots))


def train(spec: TrainSpec, out: Path, progress: bool = True, config: Path | None = None) -> dict[str, Any]:
    """Train (or go on training) a slot's policy into ``out``; returns its card."""
    env_table, algo_kwargs = hyperparameters(spec.slot, spec.algo, config)
    out.mkdir(parents=True, exist_ok=True)
    checkpoints = out / "checkpoints"
    env = make_env(spec, env_table)
    algorithm = ALGORITHMS[spec.algo]
    if spec.algo == "sac":
        algo_kwargs.setdefault("replay_buffer_class", MaskedReplayBuffer)
    resume = latest_checkpoint(checkpoints)
    if resume is not None:
        model = algorithm.load(resume, env=env, device="cpu", tensorboard_log=str(out / "tb"))
        buffer = resume.with_name(f"replay_buffer_{model.num_timesteps}_steps.pkl")
        if spec.algo == "sac" and buffer.is_file():
            model.load_replay_buffer(buffer)
        env.seed(spec.seed + model.num_timesteps)
    else:
        model = algorithm("MlpPolicy", env, seed=spec.seed, device="cpu", tensorboard_log=str(out / "tb"),
                          **algo_kwargs)
    done_before = model.num_timesteps
    earlier = _wall_before(checkpoints, done_before)
    every = max(1, spec.checkpoint_every // env.num_envs)
    callbacks = [
        CheckpointCallback(save_freq=every, save_path=str(checkpoints), name_prefix="model",
                           save_replay_buffer=spec.algo == "sac"),
        _WallClock(checkpoints / "wall.json", every, earlier),
    ]
    if progress:
        callbacks.append(_Progress(spec.steps))
    start = time.perf_counter()
    if spec.steps > done_before:
        model.learn(total_timesteps=spec.steps - done_before, callback=CallbackList(callbacks),
                    reset_num_timesteps=resume is None, tb_log_name=spec.algo)
    wall = earlier + time.perf_counter() - start
    model.save(out / "model.zip")
    from_sb3(model).save(out / "policy.npz")
    card = _card(spec, wall, model.num_timesteps, env_table, algo_kwargs)
    (out / "card.json").write_text(json.dumps(card, indent=2) + "\n")
    env.close()
    return card


def _card(spec: TrainSpec, wall: float, steps: int, env_table: dict[str, Any], algo_kwargs: dict[str, Any]) -> dict:
    """What trained the policy and how long it took (over every run of a resumed training)."""
    return {
        **asdict(spec),
        "command": f"swarm-env train {spec.slot} --algo {spec.algo} --steps {spec.steps} --seed {spec.seed}"
                   + (f" --robots {spec.robots}" if spec.slot == "wander" else "")
                   + (f" --arenas {spec.arenas}" if spec.arenas else ""),
        "env": env_table,
        "hyperparameters": {k: v for k, v in algo_kwargs.items() if isinstance(v, int | float | str | dict | list)},
        "timesteps": steps,
        "train_wall_s": wall,
        "machine": machine(),
    }
