"""Trained policies in numpy: the step's hot path runs them without torch.

A policy trained by ``swarm-env train`` (Stable-Baselines3) is a small
multilayer perceptron. :class:`MlpPolicy` holds its layers as numpy arrays
and computes the deterministic action (the Gaussian's mean for PPO, the
squashed mean for SAC) for every robot at once, so a saved ``.npz`` loads
and runs without torch installed. A ``.zip`` saved by SB3 is read with SB3
(the ``[train]`` extra) and converted on load.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from swarm_env import plugins
from swarm_env.errors import ConfigError

ACTIVATIONS = ("tanh", "relu", "identity")


@dataclass(frozen=True)
class MlpPolicy:
    """A trained policy's deterministic action, in numpy: ``weights[i]`` (out, in) and ``biases[i]`` of each
    linear layer, ``activations[i]`` after each hidden one, and ``squash`` (tanh on the output, SAC's)."""

    weights: tuple[np.ndarray, ...]
    biases: tuple[np.ndarray, ...]
    activations: tuple[str, ...]
    squash: bool

    def __post_init__(self) -> None:
        if len(self.weights) != len(self.biases) or len(self.activations) != len(self.weights) - 1:
            raise ConfigError("policy.layers", len(self.weights), "one bias per weight, one activation between two")
        for name in self.activations:
            if name not in ACTIVATIONS:
                raise ConfigError("policy.activations", name, f"one of {ACTIVATIONS}")

    @property
    def n_inputs(self) -> int:
        return int(self.weights[0].shape[1])

    def __call__(self, features: np.ndarray) -> np.ndarray:
        """The deterministic action (N, outputs), in [-1, 1], for features (N, n_inputs)."""
        x = np.asarray(features, dtype=np.float32)
        if x.ndim != 2 or x.shape[1] != self.n_inputs:
            raise ConfigError("policy input shape", x.shape, f"(N, {self.n_inputs})")
        last = len(self.weights) - 1
        for i, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            x = x @ w.T + b
            if i < last:
                x = _activate(x, self.activations[i])
        if self.squash:
            x = np.tanh(x)
        return np.clip(x, -1.0, 1.0)

    def save(self, path: Path) -> None:
        """Write the layers to an ``.npz`` that :func:`load_policy` reads without torch."""
        arrays = {f"w{i}": w for i, w in enumerate(self.weights)} | {f"b{i}": b for i, b in enumerate(self.biases)}
        np.savez(path, activations=np.array(self.activations), squash=np.array(self.squash), **arrays)


def _activate(x: np.ndarray, name: str) -> np.ndarray:
    if name == "tanh":
        return np.tanh(x)
    if name == "relu":
        return np.maximum(x, 0.0)
    return x


def from_sb3(model: object) -> MlpPolicy:
    """The deterministic actor of an SB3 PPO or SAC model with an MLP policy, as numpy arrays."""
    import torch

    policy = model.policy
    if hasattr(policy, "actor"):
        modules, head, squash = list(policy.actor.latent_pi), policy.actor.mu, True
    else:
        modules, head, squash = list(policy.mlp_extractor.policy_net), policy.action_net, False
    weights, biases, activations = [], [], []
    for module in [*modules, head]:
        if isinstance(module, torch.nn.Linear):
            weights.append(module.weight.detach().cpu().numpy().astype(np.float32))
            biases.append(module.bias.detach().cpu().numpy().astype(np.float32))
        elif isinstance(module, torch.nn.Tanh):
            activations.append("tanh")
        elif isinstance(module, torch.nn.ReLU):
            activations.append("relu")
        else:
            raise ConfigError("policy layer", type(module).__name__, "Linear, Tanh or ReLU (an SB3 MlpPolicy)")
    return MlpPolicy(tuple(weights), tuple(biases), tuple(activations), squash)


def load_policy(path: str | Path) -> MlpPolicy:
    """A trained policy from an ``.npz`` (numpy only) or an SB3 ``.zip`` (needs the ``[train]`` extra)."""
    path = Path(path)
    if path.suffix not in plugins.POLICY_FILES or not path.is_file():
        raise ConfigError("policy path", str(path), f"an existing file ending in {' or '.join(plugins.POLICY_FILES)}")
    if path.suffix == ".npz":
        with np.load(path) as data:
            count = sum(1 for key in data.files if key.startswith("w"))
            return MlpPolicy(
                tuple(data[f"w{i}"] for i in range(count)),
                tuple(data[f"b{i}"] for i in range(count)),
                tuple(str(a) for a in data["activations"]),
                bool(data["squash"]),
            )
    try:
        from stable_baselines3 import PPO, SAC
    except ImportError as error:
        raise ConfigError("policy path", str(path), "an .npz, or install the [train] extra to read .zip") from error
    algorithm = SAC if _saved_by_sac(path) else PPO
    return from_sb3(algorithm.load(path, device="cpu"))


def _saved_by_sac(path: Path) -> bool:
    """Whether an SB3 ``.zip`` holds a SAC model (its ``data`` entry names the policy's module)."""
    import json
    import zipfile

    with zipfile.ZipFile(path) as archive:
        data = json.loads(archive.read("data"))
    return "stable_baselines3.sac" in json.dumps(data.get("policy_class", {}))
