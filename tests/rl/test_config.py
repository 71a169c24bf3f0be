"""TrainConfig: YAML through safe_load, errors naming the file and the field, resolved round trip."""

from pathlib import Path

import pytest
import yaml

from baselines.rl.config import TrainConfig
from swarm_envs.config import ConfigError

ROOT = Path(__file__).resolve().parents[2]


def write(tmp_path, text: str) -> Path:
    path = tmp_path / "train.yaml"
    path.write_text(text)
    return path


def test_default_config_loads_and_round_trips(tmp_path):
    cfg = TrainConfig.from_yaml(ROOT / "configs/train/ppo_default.yaml")
    assert cfg.env.on_goal == "stay" and cfg.env.max_steps == 64
    again = TrainConfig.from_yaml(write(tmp_path, yaml.safe_dump(cfg.to_dict())))
    assert again == cfg


@pytest.mark.parametrize("text, field", [
    ("ppo: {n_stepz: 3}", "ppo.n_stepz"),
    ("ppo: {n_steps: 0}", "ppo.n_steps"),
    ("ppo: {learning_rate: fast}", "ppo.learning_rate"),
    ("algorithm: dqn", "algorithm"),
    ("worlds: [{world: 'random:rows=16'}]", "worlds[0].world"),
    ("worlds: [{world: 'thesis', envs: 0}]", "worlds[0].envs"),
    ("env: {world: thesis}", "'world'"),
    ("env: {max_steps: -1}", "max_steps"),
    ("env: {rewards: {step: x}}", "step"),
    ("network: {pi: [64, 0]}", "network.pi"),
    ("eval: {episodes: 0}", "eval.episodes"),
    ("total_timesteps: 1.5", "total_timesteps"),
    ("bogus: 1", "bogus"),
])
def test_bad_field_is_named_with_the_file(tmp_path, text, field):
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as info:
        TrainConfig.from_yaml(path)
    assert str(path) in str(info.value) and field in str(info.value)


def test_batch_size_must_divide_rollout(tmp_path):
    path = write(tmp_path, "worlds: [{world: 'thesis', envs: 1}]\nppo: {n_steps: 10, batch_size: 16}")
    with pytest.raises(ConfigError, match="batch_size 16 must divide the rollout size 40"):
        TrainConfig.from_yaml(path)


def test_finish_mode_is_refused(tmp_path):
    with pytest.raises(ConfigError, match="on_goal"):
        TrainConfig.from_yaml(write(tmp_path, "env: {on_goal: finish}"))


def test_yaml_syntax_error_names_line(tmp_path):
    with pytest.raises(ConfigError, match=r"train.yaml: line \d+: invalid YAML"):
        TrainConfig.from_yaml(write(tmp_path, "seed: 1\nppo: [\n"))
