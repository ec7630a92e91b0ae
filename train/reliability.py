"""The swarm as a k-out-of-N system (thesis 2.5, eq. 2.3 and 2.4), against the simulator's own fault onsets.

Eq. 2.3 gives the probability that at least ``k`` of ``N`` robots still work at time ``t`` when each
fails independently with exponential lifetimes of mean MTBF (eq. 2.4, lambda = 1 / MTBF):
``sum_{i=k}^{N} C(N, i) exp(-i t lambda) (1 - exp(-t lambda))^(N - i)``. (The thesis prints the
binomial coefficient as ``(i choose N)``; it is ``(N choose i)``.) :func:`simulated_survival` draws the
same swarm's onsets with the fault injector the experiments use (``onset = "exponential"``), episode after
episode, and counts the share with at least ``k`` robots not yet struck at each time: where the two
curves part, the simulator's onsets are not the model's.
"""

from __future__ import annotations

from math import comb
from pathlib import Path

import numpy as np

from swarm_env.faults import FaultInjector, FaultSpec

THESIS_EXAMPLE = {"k": 10, "n": 20, "mtbf": 800.0, "horizon": 1800.0}
"""Figure 2.7's swarm: 10 of 20 robots needed, an MTBF of 800 s, over 1800 s."""


def k_out_of_n(k: int, n: int, t: np.ndarray, mtbf: float) -> np.ndarray:
    """Eq. 2.3: the probability that at least ``k`` of ``n`` robots work at each time ``t`` (s)."""
    alive = np.exp(-np.asarray(t, dtype=float) / mtbf)
    return sum(comb(n, i) * alive**i * (1.0 - alive) ** (n - i) for i in range(k, n + 1))


def simulated_survival(k: int, n: int, t: np.ndarray, mtbf: float, episodes: int = 2000,
                       seed: int = 0) -> np.ndarray:
    """The share of ``episodes`` in which at least ``k`` of ``n`` robots are not yet struck at each time
    ``t``, each robot given a fault with an exponential onset of mean ``mtbf`` by the fault injector,
    one seeded generator for all episodes."""
    injector = FaultInjector((FaultSpec("power", "death", onset="exponential", onset_time=mtbf, count=n),), n)
    rng = np.random.default_rng(seed)
    onsets = np.empty((episodes, n))
    for episode in range(episodes):
        injector.reset(rng)
        onsets[episode] = injector.onset
    working = (onsets[:, :, None] > np.asarray(t, dtype=float)[None, None, :]).sum(axis=1)
    return (working >= k).mean(axis=0)


def draw(path: Path, k: int, n: int, mtbf: float, horizon: float, episodes: int = 2000) -> float:
    """Write eq. 2.3's curve and the simulated one to ``path``; returns the largest gap between them."""
    from swarm_env.train.plots import check_path, new_figure

    check_path(path)
    t = np.linspace(0.0, horizon, 181)
    model, simulated = k_out_of_n(k, n, t, mtbf), simulated_survival(k, n, t, mtbf, episodes)
    figure = new_figure(7.0)
    axes = figure.subplots()
    axes.plot(t, model, color="tab:red", label="eq. 2.3")
    axes.plot(t, simulated, color="tab:blue", linestyle="--", label=f"fault injector, {episodes} episodes")
    axes.set_xlabel("time, s")
    axes.set_ylabel(f"P(at least {k} of {n} robots work)")
    axes.set_title(f"k-out-of-N reliability, MTBF {mtbf:g} s")
    axes.legend(loc="upper right", fontsize=8)
    figure.savefig(path)
    return float(np.abs(model - simulated).max())
