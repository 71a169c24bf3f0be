"""Training callbacks: the env's episode metrics into SB3's logger and a curve, and a progress bar.

The adapter puts the env's metrics dict (ISR, success, refusals, ...) on the first slot of a
copy whose episode ended, and SB3's Monitor-style record (per-robot return) on every slot;
both are averaged per rollout, which is one point of the learning curve.
"""

from __future__ import annotations

import time

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from baselines.rl.vec_env import EPISODE_KEY

CURVE_FIELDS = ("timesteps", "seconds", "episodes", "isr", "success", "refusals", "return")


class SwarmMetricsCallback(BaseCallback):
    def __init__(self) -> None:
        super().__init__()
        self.rows: list[dict[str, float]] = []
        self._start = time.perf_counter()
        self._clear()

    def _clear(self) -> None:
        self._isr: list[float] = []
        self._success: list[float] = []
        self._refusals: list[float] = []
        self._returns: list[float] = []

    def _on_step(self) -> bool:
        for info in self.locals["infos"]:
            ep = info.get(EPISODE_KEY)
            if ep is not None:
                self._isr.append(float(ep["isr"]))
                self._success.append(float(ep["success"]))
                self._refusals.append(float(ep["refusals"]))
            mon = info.get("episode")
            if mon is not None:
                self._returns.append(float(mon["r"]))
        return True

    def _on_rollout_end(self) -> None:
        if not self._isr:
            return
        row = {
            "timesteps": float(self.num_timesteps),
            "seconds": time.perf_counter() - self._start,
            "episodes": float(len(self._isr)),
            "isr": float(np.mean(self._isr)),
            "success": float(np.mean(self._success)),
            "refusals": float(np.mean(self._refusals)),
            "return": float(np.mean(self._returns)) if self._returns else float("nan"),
        }
        self.rows.append(row)
        for key in ("isr", "success", "refusals", "return"):
            self.logger.record(f"swarm/{key}", row[key])
        self._clear()


class ProgressBarCallback(BaseCallback):
    """A tqdm bar over timesteps (SB3's own bar needs ``rich``, which is not a dependency)."""

    def __init__(self, total: int) -> None:
        super().__init__()
        self.total = total
        self._bar = None

    def _on_training_start(self) -> None:
        from tqdm.auto import tqdm

        self._bar = tqdm(total=self.total, unit="step", unit_scale=True, smoothing=0.05)

    def _on_step(self) -> bool:
        self._bar.update(self.training_env.num_envs)
        return True

    def _on_training_end(self) -> None:
        if self._bar is not None:
            self._bar.close()
