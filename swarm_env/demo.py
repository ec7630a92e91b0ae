"""``make demo``: ten e-pucks wander the foraging arena for one simulated minute.

Prints what the swarm did (true distance, energy, mean power, radio
traffic), the wall-clock speed, and writes the last frame to
``results/demo.png``.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

import swarm_env
from swarm_env.agents.wander import BraitenbergWander


def main(seconds: float = 60.0, seed: int = 11) -> None:
    env = swarm_env.make("Foraging-v0", n_robots=10, render_mode="rgb_array")
    obs = env.reset_array(seed=seed)
    policy = BraitenbergWander()
    steps = round(seconds / env.config.dt)
    start = time.perf_counter()
    for _ in range(steps):
        obs, _, _, _ = env.step_array(policy(obs))
    wall = time.perf_counter() - start
    sim = env.sim
    truth = sim.ground_truth()
    print(f"{env.config.n_robots} robots, {sim.time:.1f} simulated s in {wall:.2f} s wall "
          f"(real-time factor {sim.time / wall:.0f}x)")
    print(f"true distance per robot: mean {truth['distance'].mean():.2f} m")
    print(f"energy per robot: mean {truth['energy_used'].mean():.1f} J "
          f"({truth['energy_used'].mean() / sim.time:.2f} W)")
    print(f"radio: {int(sim.radio.delivered.sum())} packets delivered, {int(sim.radio.dropped.sum())} dropped")
    frame = env.render()
    out = Path("results")
    out.mkdir(exist_ok=True)
    import pygame

    surface = pygame.surfarray.make_surface(np.transpose(frame, (1, 0, 2)))
    pygame.image.save(surface, str(out / "demo.png"))
    print(f"last frame: {out / 'demo.png'}")
    env.close()


if __name__ == "__main__":
    main()
