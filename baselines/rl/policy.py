"""A trained PPO network behind the same Policy protocol as the scripted policies.

The network is decentralized: each robot acts on its own observation window (and its action
mask, for a MaskablePPO model); ``reset`` reads nothing from the env but its spaces, which
it checks against the ones the model was trained on. All live robots go through the network
in one batch per step.
"""

from __future__ import annotations

import json
import time
import zipfile
from pathlib import Path
from typing import Any

import numpy as np


def _algorithm_of(path: Path):
    """The SB3 algorithm class that saved ``path`` (read from the zip's JSON part, no unpickling)."""
    try:
        with zipfile.ZipFile(path) as archive:
            data = json.loads(archive.read("data"))
    except (OSError, zipfile.BadZipFile, KeyError, json.JSONDecodeError) as err:
        raise ValueError(f"{path}: not a stable-baselines3 model file ({err})") from None
    policy_class = data.get("policy_class")
    module = policy_class.get("__module__", "") if isinstance(policy_class, dict) else ""
    if module.startswith("sb3_contrib.common.maskable"):
        try:
            from sb3_contrib import MaskablePPO
        except ImportError:
            raise ImportError(f"{path} is a MaskablePPO model: install sb3-contrib "
                              f"(pip install 'swarm-envs[rl]')") from None
        return MaskablePPO
    from stable_baselines3 import PPO

    return PPO


class LearnedPolicy:
    """Actions from a stable-baselines3 (Maskable)PPO model file, deterministic or sampled, on CPU.

    Security: a model file is a zip archive with a pickle inside (SB3's format); loading it can
    run arbitrary code. Load only models from trusted sources, such as the one shipped in
    ``models/`` or one you trained yourself.

    ``deterministic=True`` takes the most probable action; ``False`` samples from the
    network's distribution with a generator seeded by ``reset(env, seed)``, so sampled runs
    repeat for a seed.
    """

    def __init__(self, model: Any, deterministic: bool = True, name: str | None = None,
                 source: str = "<model>") -> None:
        import torch

        self.model = model
        self.policy = model.policy
        self.policy.set_training_mode(False)
        self.deterministic = deterministic
        self.source = source
        self.masked = type(model).__name__ == "MaskablePPO"
        self.name = name or ("ppo" if deterministic else "ppo-sampled")
        self.observation_shape = tuple(model.observation_space.shape)
        self.n_actions = int(model.action_space.n)
        self._torch = torch
        from stable_baselines3.common.preprocessing import preprocess_obs

        self._preprocess = preprocess_obs
        self._rng = np.random.default_rng()
        self._steps = 0
        self._seconds = 0.0

    @classmethod
    def load(cls, path: str | Path, deterministic: bool = True, device: str = "cpu",
             name: str | None = None, threads: int | None = 1) -> LearnedPolicy:
        """Load a model saved by ``swarm-envs train`` (or any SB3 PPO/MaskablePPO on this env).

        ``threads`` sets torch's intra-op thread count for the process (torch has no per-model
        setting): a step is one small batch, for which extra threads only add synchronization
        -- on a loaded machine 2 threads made a step 20x slower than 1. ``None`` leaves it alone.
        """
        path = Path(path)
        if threads is not None:
            import torch

            torch.set_num_threads(int(threads))
        if not path.is_file():
            raise FileNotFoundError(f"no model file at {path}")
        algorithm = _algorithm_of(path)
        model = algorithm.load(str(path), device=device)
        return cls(model, deterministic=deterministic, name=name, source=str(path))

    # -- Policy protocol -------------------------------------------------------------------
    def reset(self, env: Any, seed: int | None = None) -> None:
        agent = env.possible_agents[0]
        shape = tuple(env.observation_space(agent).shape)
        if shape != self.observation_shape:
            raise ValueError(
                f"{self.source}: the model was trained on observation windows {self.observation_shape} "
                f"(obs_radius {(self.observation_shape[-1] - 1) // 2}) but this environment gives {shape} "
                f"(obs_radius {(shape[-1] - 1) // 2}); build the env with the model's obs_radius"
            )
        n = int(env.action_space(agent).n)
        if n != self.n_actions:
            raise ValueError(
                f"{self.source}: the model has {self.n_actions} actions "
                f"(connectivity {8 if self.n_actions == 9 else 4}) but this environment has {n}; "
                f"build the env with the model's connectivity"
            )
        self._rng = np.random.default_rng(seed)
        self._steps = 0
        self._seconds = 0.0

    def act(self, observations: dict[str, np.ndarray], infos: dict[str, dict]) -> dict[str, int]:
        agents = list(observations)
        if not agents:
            return {}
        t0 = time.perf_counter()
        batch = np.stack([observations[a] for a in agents]).astype(np.float32, copy=False)
        if batch.shape[1:] != self.observation_shape:
            raise ValueError(f"{self.source}: observation shape {batch.shape[1:]} does not match the model's "
                             f"{self.observation_shape}")
        logits = self._logits(batch)
        if self.masked:
            masks = np.stack([np.asarray(infos[a]["action_mask"], dtype=bool) for a in agents])
            logits = np.where(masks, logits, -np.inf)
        if self.deterministic:
            chosen = logits.argmax(axis=1)
        else:
            z = logits - logits.max(axis=1, keepdims=True)
            p = np.exp(z)
            p /= p.sum(axis=1, keepdims=True)
            u = self._rng.random(len(agents))[:, None]
            chosen = np.minimum((p.cumsum(axis=1) < u).sum(axis=1), self.n_actions - 1)
        self._steps += 1
        self._seconds += time.perf_counter() - t0
        return {a: int(c) for a, c in zip(agents, chosen, strict=True)}

    def stats(self) -> dict[str, Any]:
        return {"network_steps": self._steps, "network_seconds": self._seconds}

    # -- pieces ----------------------------------------------------------------------------
    def _logits(self, batch: np.ndarray) -> np.ndarray:
        """The actor head alone (SB3's ``get_distribution`` would also build a distribution object)."""
        torch = self._torch
        policy = self.policy
        with torch.no_grad():
            obs = torch.as_tensor(batch, device=policy.device)
            obs = self._preprocess(obs, policy.observation_space, normalize_images=policy.normalize_images)
            features = policy.pi_features_extractor(obs)
            logits = policy.action_net(policy.mlp_extractor.forward_actor(features))
        return logits.cpu().numpy().astype(np.float64)
