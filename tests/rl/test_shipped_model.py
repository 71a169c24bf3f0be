"""The model shipped in models/ loads, matches its config, and beats random actions by far.

Floors were measured on these 20 held-out worlds (seeds 100..119, never drawn in training)
and set with margin: see the comments at the thresholds.
"""

from pathlib import Path

import pytest

pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")
pytest.importorskip("sb3_contrib")

from baselines.policy import RandomPolicy  # noqa: E402
from baselines.rl.config import TrainConfig  # noqa: E402
from baselines.rl.evaluate import evaluate_policy, summarize  # noqa: E402
from baselines.rl.policy import LearnedPolicy  # noqa: E402
from swarm_envs.config import EnvConfig  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
MODEL = ROOT / "models" / "ppo_default.zip"
WORLD = "random:rows=16,cols=16,n_robots=8,density=0.2"
SEEDS = range(100, 120)


@pytest.fixture(scope="module")
def random_isr():
    return summarize(evaluate_policy(RandomPolicy(), WORLD, SEEDS, EnvConfig(max_steps=64)))["isr"]


def test_shipped_files_are_small_and_consistent():
    assert MODEL.stat().st_size < 5 * 2**20
    assert (ROOT / "models" / "ppo_default.png").stat().st_size > 0
    shipped = TrainConfig.from_yaml(ROOT / "models" / "ppo_default.yaml")
    assert shipped == TrainConfig.from_yaml(ROOT / "configs" / "train" / "ppo_default.yaml")


# measured on these seeds: sampled 0.981, deterministic 0.675 (argmax deadlocks: see the report), random 0.006
@pytest.mark.parametrize("deterministic, floor", [(False, 0.9), (True, 0.5)])
def test_shipped_model_beats_random_by_far(random_isr, deterministic, floor):
    policy = LearnedPolicy.load(MODEL, deterministic=deterministic)
    isr = summarize(evaluate_policy(policy, WORLD, SEEDS, EnvConfig(max_steps=64)))["isr"]
    assert random_isr < 0.05  # measured 0.006
    assert isr >= floor and isr >= random_isr + 0.5, (isr, random_isr)
