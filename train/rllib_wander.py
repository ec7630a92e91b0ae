"""The wander slot trained with RLlib PPO, for users who outgrow one machine (the ``[rllib]`` extra).

RLlib reads the slot through PettingZoo: :class:`swarm_env.train.slot_parallel.WanderSlotParallelEnv`
under RLlib's ``ParallelPettingZooEnv``, every robot mapped to one shared
policy (``wander``), the same reward and masking as the SB3 VecEnv. On one
machine it runs its env runners as local processes; on a cluster,
``ray.init(address=...)`` (or ``RAY_ADDRESS``) before :func:`train`, and
more ``env_runners``, spread the sampling::

    python -m swarm_env.train.rllib_wander --iterations 50 --env-runners 2 --out results/rllib/wander

Each iteration prints its sampled steps and the mean return of the
episodes it finished; ``--out`` saves the algorithm's checkpoint at the end.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

POLICY = "wander"
ENV_NAME = "swarm_env_wander_slot"


def config(
    seed: int = 0, env_runners: int = 0, train_batch: int = 4000, max_time: float = 600.0, **overrides: Any
) -> Any:
    """The PPO config: the wander slot of ``Foraging-v0`` (with ``overrides``), one shared policy."""
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv
    from ray.tune.registry import register_env

    from swarm_env.train.slot_parallel import WanderSlotParallelEnv

    def make(env_config: dict[str, Any]) -> ParallelPettingZooEnv:
        worker_seed = seed + int(getattr(env_config, "worker_index", 0))
        return ParallelPettingZooEnv(WanderSlotParallelEnv(seed=worker_seed, max_time=max_time, **overrides))

    register_env(ENV_NAME, make)
    return (
        PPOConfig()
        .environment(ENV_NAME)
        .framework("torch")
        .multi_agent(policies={POLICY}, policy_mapping_fn=lambda agent_id, *args, **kwargs: POLICY)
        .env_runners(num_env_runners=env_runners)
        .training(train_batch_size_per_learner=train_batch, minibatch_size=min(train_batch, 1000), num_epochs=5,
                  gamma=0.995, lr=3e-4)
        .debugging(seed=seed)
    )


def train(iterations: int, out: Path | None = None, **settings: Any) -> list[dict[str, float]]:
    """Run ``iterations`` PPO iterations (starting a local Ray when none is running); returns, for each,
    the env steps sampled and the mean return of the episodes it finished (NaN when none did)."""
    import ray

    if not ray.is_initialized():
        ray.init(include_dashboard=False, log_to_driver=False)
    algo = config(**settings).build_algo()
    history = []
    for _ in range(iterations):
        result = algo.train()
        runners = result.get("env_runners", {})
        history.append({
            "env_steps": float(runners.get("num_env_steps_sampled", 0)),
            "return_mean": float(runners.get("episode_return_mean", float("nan"))),
        })
    if out is not None:
        algo.save_to_path(str(Path(out).resolve()))
    algo.stop()
    return history


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--env-runners", type=int, default=0)
    parser.add_argument("--train-batch", type=int, default=4000)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    history = train(args.iterations, args.out, seed=args.seed, env_runners=args.env_runners,
                    train_batch=args.train_batch)
    for i, row in enumerate(history, 1):
        print(f"iteration {i}: {row['env_steps']:.0f} env steps, mean episode return {row['return_mean']:.2f}")


if __name__ == "__main__":
    main()
