"""SB3 PPO training throughput: our wander-slot VecEnv beside PettingZoo MPE2 ``simple_spread_v4``.

Three sides train PPO with the same settings (``train/configs/wander.toml``'s
``[ppo]`` table: rollout length, minibatch, epochs, network), from scratch,
for the same number of samples, one after the other in each round:

* ``ours 1x10``: :class:`swarm_env.train.vec_env.WanderVecEnv`, one foraging arena of
  10 robots (10 sub-envs);
* ``ours 4x10``: four arenas of 10 robots (40 sub-envs), the training default;
* ``mpe2``: ``simple_spread_v4`` (3 agents, continuous actions) through
  SuperSuit's ``pettingzoo_env_to_vec_env_v1`` and ``concat_vec_envs_v1``,
  13 copies (39 sub-envs). SuperSuit's SB3 VecEnv cannot be seeded, so this
  side runs unseeded.
* ``ppo alone``: a VecEnv of the wander slot's 40 sub-envs and spaces that
  returns zeros and costs nothing, so its figure is PPO's own ceiling on
  this machine: no env can train faster than it.

Then, outside training, it times the 4 x 10 VecEnv's own step under random
actions, and its four simulators' steps alone under the same wheels, per
sample. Beside PPO's own cost per sample (from ``ppo alone``) these show
where a training sample's time goes, and the ceiling a VecEnv that cost
nothing beyond the simulator's step would reach (``free wrapper``).

Printed: each side's samples per second (median over rounds) and the median
of the rounds' ratios of ours over MPE2's. Each run appends a row per side
to ``bench/results.csv`` with the date, the machine and the commit. Needs
the ``[train]`` and ``[bench]`` extras.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from result_rows import append_rows

from swarm_env.train.training import hyperparameters

MPE2_COPIES = 13


def ours(arenas: int) -> Callable[[], Any]:
    from swarm_env.train.vec_env import WanderVecEnv

    return lambda: WanderVecEnv("Foraging-v0", arenas=arenas, seed=0)


def ppo_alone() -> Any:
    """A VecEnv with the 4 x 10 wander slot's sub-envs and spaces that does no work."""
    from swarm_env.train.vec_base import ArrayVecEnv
    from swarm_env.train.vec_env import WanderVecEnv

    class NullVecEnv(ArrayVecEnv):
        def reset(self) -> Any:
            return np.zeros((self.num_envs, *self.observation_space.shape), dtype=np.float32)

        def step_async(self, actions: Any) -> None:
            return None

        def step_wait(self) -> Any:
            n = self.num_envs
            return self.reset(), np.zeros(n, dtype=np.float32), np.zeros(n, dtype=bool), [{} for _ in range(n)]

    shape = WanderVecEnv("Foraging-v0", arenas=4, seed=0)
    return NullVecEnv(shape.num_envs, shape.observation_space, shape.action_space)


def mpe2() -> Any:
    import supersuit
    from mpe2 import simple_spread_v4

    env = simple_spread_v4.parallel_env(N=3, max_cycles=25, continuous_actions=True)
    env = supersuit.pettingzoo_env_to_vec_env_v1(env)
    return supersuit.concat_vec_envs_v1(env, MPE2_COPIES, num_cpus=0, base_class="stable_baselines3")


def samples_per_second(make_env: Callable[[], Any], samples: int, seeded: bool) -> float:
    """PPO (SB3's, with the wander slot's settings) from scratch on ``make_env()`` for ``samples`` samples."""
    from stable_baselines3 import PPO

    _, settings = hyperparameters("wander", "ppo")
    env = make_env()
    model = PPO("MlpPolicy", env, device="cpu", seed=0 if seeded else None, **settings)
    start = time.perf_counter()
    model.learn(total_timesteps=samples)
    elapsed = time.perf_counter() - start
    env.close()
    return model.num_timesteps / elapsed


def step_costs(samples: int) -> tuple[float, float]:
    """Seconds per sample of the 4 x 10 VecEnv's step under uniform random actions, and of its simulators'
    steps alone under the same wheel commands."""
    from swarm_env.train.vec_env import WanderVecEnv

    env = WanderVecEnv("Foraging-v0", arenas=4, seed=0)
    env.reset()
    steps = samples // env.num_envs
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (steps, env.num_envs, 2)).astype(np.float32)
    start = time.perf_counter()
    for action in actions:
        env.step(action)
    vec = (time.perf_counter() - start) / (steps * env.num_envs)
    for arena, sim in enumerate(env.sims):
        sim.reset(arena)
    wheels = actions.astype(float).reshape(steps, env.arenas, env.n_robots, 2)
    start = time.perf_counter()
    for step in wheels:
        for sim, arena_wheels in zip(env.sims, step, strict=True):
            sim.step(arena_wheels)
    return vec, (time.perf_counter() - start) / (steps * env.num_envs)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--samples", type=int, default=60_000)
    args = parser.parse_args()
    sides = {"ours 1x10": (ours(1), True), "ours 4x10": (ours(4), True), "mpe2": (mpe2, False),
             "ppo alone": (ppo_alone, True)}
    fps: dict[str, list[float]] = {name: [] for name in sides}
    for _ in range(args.repeats):
        for name, (make_env, seeded) in sides.items():
            fps[name].append(samples_per_second(make_env, args.samples, seeded))
    print(f"SB3 PPO training, samples/s, median of {args.repeats} rounds of {args.samples} samples each")
    rows = []
    for name, values in fps.items():
        ratio = statistics.median(v / m for v, m in zip(values, fps["mpe2"], strict=True))
        print(f"  {name:>10}: {statistics.median(values):>8.0f}   x MPE2 {ratio:.2f}")
        rows.append({"benchmark": "ppo_fps", "side": name, "value": round(statistics.median(values)),
                     "unit": "samples/s", "ratio": round(ratio, 2), "ratio_to": "mpe2", "repeats": args.repeats})
    ppo = 1.0 / statistics.median(fps["ppo alone"])
    costs = [step_costs(args.samples) for _ in range(args.repeats)]
    vec = statistics.median(c[0] for c in costs)
    sim = statistics.median(c[1] for c in costs)
    trained = 1.0 / statistics.median(fps["ours 4x10"])
    print(f"A 4x10 training sample, as shares of its time: PPO {ppo / trained:.2f}, VecEnv step {vec / trained:.2f} "
          f"(simulator step {sim / trained:.2f}), the rest {(trained - ppo - vec) / trained:.2f}")
    ceiling = 1.0 / (ppo + sim) / statistics.median(fps["mpe2"])
    print(f"  free wrapper (PPO + simulator step alone): x MPE2 {ceiling:.2f}")
    rows.append({"benchmark": "ppo_fps", "side": "free wrapper", "value": round(1.0 / (ppo + sim)),
                 "unit": "samples/s", "ratio": round(ceiling, 2), "ratio_to": "mpe2", "repeats": args.repeats})
    append_rows(rows)


if __name__ == "__main__":
    main()
