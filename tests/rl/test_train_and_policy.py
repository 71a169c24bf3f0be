"""Training smoke run (seconds) and the LearnedPolicy built on its model."""

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("torch")
pytest.importorskip("stable_baselines3")
pytest.importorskip("sb3_contrib")

from baselines.policy import Policy, run_episode  # noqa: E402
from baselines.rl.config import TrainConfig  # noqa: E402
from baselines.rl.policy import LearnedPolicy  # noqa: E402
from baselines.rl.train import CONFIG_FILE, CURVE_CSV, CURVE_PNG, EVAL_FILE, MODEL_FILE, main  # noqa: E402
from swarm_envs import parallel_env  # noqa: E402
from swarm_envs.worlds import parse_spec  # noqa: E402

SMOKE = """
name: smoke
seed: 3
total_timesteps: 1500
env: {max_steps: 12, obs_radius: 3}
worlds:
  - {world: "random:rows=8,cols=8,n_robots=4,density=0.1", envs: 2}
  - {world: "thesis:rows=10,cols=20,n_robots=4", envs: 1}
ppo: {n_steps: 32, batch_size: 128, n_epochs: 2}
network: {pi: [32], vf: [32]}
eval: {world: "random:rows=8,cols=8,n_robots=4,density=0.1", episodes: 2, max_steps: 12}
"""
HELD_OUT = "random:rows=9,cols=9,n_robots=5,density=0.15"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    root = tmp_path_factory.mktemp("rl")
    config = root / "smoke.yaml"
    config.write_text(SMOKE)
    return main(config, root / "run", progress=False)


def new_env(**kw):
    kw.setdefault("obs_radius", 3)
    return parallel_env(world=parse_spec(HELD_OUT), max_steps=15, **kw)


def test_run_directory_holds_model_config_and_curve(run):
    for name in (MODEL_FILE, CONFIG_FILE, CURVE_PNG, CURVE_CSV, EVAL_FILE):
        assert (run / name).stat().st_size > 0, name
    assert (run / CURVE_PNG).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    resolved = TrainConfig.from_yaml(run / CONFIG_FILE)
    assert resolved == TrainConfig.from_dict(yaml.safe_load(SMOKE))
    rows = list(csv.DictReader(open(run / CURVE_CSV)))
    assert rows and all(0.0 <= float(r["isr"]) <= 1.0 for r in rows)
    steps = [float(r["timesteps"]) for r in rows]
    assert steps == sorted(steps) and steps[-1] >= 1500
    summary = json.loads((run / EVAL_FILE).read_text())
    assert summary["timesteps"] >= 1500 and summary["eval_seeds"] == [0, 1]
    for mode in ("deterministic", "sampled"):
        assert summary[f"eval_{mode}"]["episodes"] == 2 and 0.0 <= summary[f"eval_{mode}"]["isr"] <= 1.0


def test_loaded_policy_acts_through_env_step_on_a_new_world(run):
    policy = LearnedPolicy.load(run / MODEL_FILE)
    assert isinstance(policy, Policy)
    env = new_env()
    result = run_episode(env, policy, seed=11)
    assert result.actions.shape[1] == 5 and len(result.actions) >= 1
    assert ((result.actions >= 0) & (result.actions < 9)).all()
    assert result.policy_stats["network_steps"] == len(result.actions)


def test_deterministic_actions_survive_save_and_load(run, tmp_path):
    first = LearnedPolicy.load(run / MODEL_FILE)
    first.model.save(tmp_path / "again.zip")
    second = LearnedPolicy.load(tmp_path / "again.zip")
    env = new_env()
    a = run_episode(env, first, seed=5).actions
    b = run_episode(env, second, seed=5).actions
    np.testing.assert_array_equal(a, b)


def test_deterministic_actions_match_sb3_predict(run):
    policy = LearnedPolicy.load(run / MODEL_FILE)
    env = new_env()
    obs, infos = env.reset(seed=2)
    policy.reset(env, seed=2)
    ours = policy.act(obs, infos)
    batch = np.stack([obs[a] for a in env.agents])
    masks = np.stack([infos[a]["action_mask"] for a in env.agents]).astype(bool)
    theirs, _ = policy.model.predict(batch, deterministic=True, action_masks=masks)
    assert [ours[a] for a in env.agents] == [int(x) for x in theirs]


def test_sampled_actions_repeat_per_seed_and_respect_masks(run):
    policy = LearnedPolicy.load(run / MODEL_FILE, deterministic=False)
    env = new_env()
    a = run_episode(env, policy, seed=4).actions
    b = run_episode(env, policy, seed=4).actions
    c = run_episode(env, policy, seed=5, options={"world": env.world}).actions
    np.testing.assert_array_equal(a, b)
    assert a.shape != c.shape or not np.array_equal(a, c)
    obs, infos = env.reset(seed=9)
    policy.reset(env, seed=9)
    for _ in range(20):
        acts = policy.act(obs, infos)
        assert all(infos[agent]["action_mask"][act] for agent, act in acts.items())


def test_wrong_observation_window_is_refused_clearly(run):
    policy = LearnedPolicy.load(run / MODEL_FILE)
    env = new_env(obs_radius=5)
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"obs_radius 3.*obs_radius 5"):
        policy.reset(env, seed=0)
    env4 = new_env(connectivity=4)
    env4.reset(seed=0)
    with pytest.raises(ValueError, match="connectivity"):
        policy.reset(env4, seed=0)


def test_load_errors_name_the_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.zip"):
        LearnedPolicy.load(tmp_path / "nope.zip")
    junk = Path(tmp_path / "junk.zip")
    junk.write_text("not a zip")
    with pytest.raises(ValueError, match="junk.zip: not a stable-baselines3 model"):
        LearnedPolicy.load(junk)


def test_seeded_training_repeats_bit_for_bit(tmp_path):
    import torch

    from baselines.rl.train import train

    cfg = TrainConfig.from_dict({**yaml.safe_load(SMOKE), "total_timesteps": 300, "eval": None})
    a = LearnedPolicy.load(train(cfg, tmp_path / "a", progress=False) / MODEL_FILE).policy.state_dict()
    b = LearnedPolicy.load(train(cfg, tmp_path / "b", progress=False) / MODEL_FILE).policy.state_dict()
    assert a.keys() == b.keys()
    assert all(torch.equal(a[k], b[k]) for k in a)


def test_plain_ppo_models_load_and_act_unmasked(tmp_path):
    from baselines.rl.train import train

    cfg = TrainConfig.from_dict({**yaml.safe_load(SMOKE), "algorithm": "ppo", "total_timesteps": 300,
                                 "eval": None})
    policy = LearnedPolicy.load(train(cfg, tmp_path, progress=False) / MODEL_FILE)
    assert type(policy.model).__name__ == "PPO" and not policy.masked
    result = run_episode(new_env(), policy, seed=1)
    assert len(result.actions) >= 1


def test_a_failed_training_run_leaves_no_partial_output(tmp_path, monkeypatch):
    import baselines.rl.train as train_module

    def broken_curve(rows, out):
        raise RuntimeError("disk full")

    monkeypatch.setattr(train_module, "write_curve", broken_curve)
    cfg = TrainConfig.from_dict({**yaml.safe_load(SMOKE), "total_timesteps": 100, "eval": None})
    out = tmp_path / "runs" / "smoke"
    out.mkdir(parents=True)
    (out / "earlier.txt").write_text("kept")
    with pytest.raises(RuntimeError, match="disk full"):
        train_module.train(cfg, out, progress=False)
    assert sorted(p.name for p in out.iterdir()) == ["earlier.txt"]
    assert sorted(p.name for p in out.parent.iterdir()) == ["smoke"]  # no staging directory left
