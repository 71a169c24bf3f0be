"""SwarmVecEnv: one slot per robot, new worlds at every reset, SB3's auto-reset contract."""

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from baselines.rl.vec_env import EPISODE_KEY, TRAIN_SEED_MIN, SwarmVecEnv  # noqa: E402
from swarm_envs.config import ConfigError, EnvConfig  # noqa: E402

SOURCES = [("random:rows=8,cols=8,n_robots=3,density=0.1", 2), ("thesis:rows=10,cols=20,n_robots=4", 1)]


def make(seed=0, max_steps=5):
    return SwarmVecEnv(EnvConfig(max_steps=max_steps, obs_radius=2), SOURCES, seed=seed)


def test_slots_and_spaces():
    vec = make()
    assert vec.num_envs == 3 + 3 + 4
    assert vec.observation_space.shape == (4, 5, 5)
    obs = vec.reset()
    assert obs.shape == (10, 4, 5, 5) and obs.dtype == np.float32
    # the slot rows are the env's own observation windows, robot by robot
    env = vec.envs[2]
    windows = env._observations(env.possible_agents)
    np.testing.assert_array_equal(obs[6:], np.stack([windows[a] for a in env.possible_agents]))
    np.testing.assert_array_equal(np.stack(vec.env_method("action_masks")), env_masks(vec))


def env_masks(vec):
    return np.concatenate([e.action_masks().astype(bool) for e in vec.envs])


def test_auto_reset_draws_new_worlds_from_training_seeds():
    vec = make(max_steps=3)
    vec.reset()
    first = [e.world for e in vec.envs]
    for t in range(3):
        obs, rew, done, infos = vec.step(np.zeros(vec.num_envs, dtype=np.int64))
        assert done.all() == (t == 2)
    assert all(info["TimeLimit.truncated"] or info.get(EPISODE_KEY, {}).get("success") for info in infos)
    assert all("terminal_observation" in i and i["episode"]["l"] == 3 for i in infos)
    # one metrics record per env copy, on its first slot
    assert [i for i, info in enumerate(infos) if EPISODE_KEY in info] == [0, 3, 6]
    assert set(infos[0][EPISODE_KEY]) >= {"isr", "success", "refusals"}
    second = [e.world for e in vec.envs]
    assert all(a != b for a, b in zip(first, second, strict=True))
    for world in first + second:
        assert int(world.name.rsplit("-s", 1)[1]) >= TRAIN_SEED_MIN
    np.testing.assert_array_equal(np.stack(vec.env_method("action_masks")), env_masks(vec))
    assert all(e.step_count == 0 for e in vec.envs)


def test_rewards_are_per_robot_returns():
    vec = make(max_steps=4)
    vec.reset()
    rng = np.random.default_rng(1)
    total = np.zeros(vec.num_envs)
    for _ in range(4):
        _, rew, done, infos = vec.step(rng.integers(9, size=vec.num_envs))
        total += rew
    np.testing.assert_allclose([i["episode"]["r"] for i in infos], total, rtol=1e-6)


def test_seeded_streams_repeat():
    def names(seed):
        vec = make(seed=seed, max_steps=2)
        vec.reset()
        for _ in range(2):
            vec.step(np.zeros(vec.num_envs, dtype=np.int64))
        return [e.world.name for e in vec.envs]

    assert names(7) == names(7)
    assert names(7) != names(8)


def test_finish_mode_and_bad_sources_are_refused():
    with pytest.raises(ConfigError, match="on_goal='stay'"):
        SwarmVecEnv(EnvConfig(on_goal="finish"), SOURCES)
    with pytest.raises(ConfigError, match=r"worlds\[0\].envs"):
        SwarmVecEnv(EnvConfig(), [("thesis", 0)])
