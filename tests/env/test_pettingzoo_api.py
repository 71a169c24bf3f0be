"""PettingZoo's and Gymnasium's own conformance tests on generated and loaded worlds."""

import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test, render_test
from pettingzoo.test.state_test import state_test

import swarm_envs
from swarm_envs.worlds import WorldSpec, named, random_world, thesis_world

WORLDS = {
    "random-spec": lambda: WorldSpec("random", {"rows": 9, "cols": 11, "n_robots": 6, "density": 0.2}),
    "thesis-spec": lambda: WorldSpec("thesis", {"rows": 10, "cols": 20, "n_robots": 4}),
    "thesis-fixed": lambda: thesis_world(10, 20, 5, seed=3),
    "catalog": lambda: named("corridor-head-on"),
}
SETTINGS = [(c, g) for c in (8, 4) for g in ("stay", "finish")]


def make_env(world_key, connectivity, on_goal, **kw):
    return swarm_envs.parallel_env(world=WORLDS[world_key](), connectivity=connectivity, on_goal=on_goal,
                                   max_steps=40, **kw)


@pytest.mark.parametrize("connectivity,on_goal", SETTINGS)
@pytest.mark.parametrize("world_key", list(WORLDS))
def test_parallel_api(world_key, connectivity, on_goal):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the API test reports problems as warnings: make them fail
        parallel_api_test(make_env(world_key, connectivity, on_goal), num_cycles=200)


@pytest.mark.parametrize("connectivity,on_goal", SETTINGS)
@pytest.mark.parametrize("world_key", ["random-spec", "catalog"])
def test_parallel_seed(world_key, connectivity, on_goal):
    parallel_seed_test(lambda: make_env(world_key, connectivity, on_goal), num_cycles=100)


@pytest.mark.parametrize("connectivity,on_goal", SETTINGS)
@pytest.mark.parametrize("world_key", ["random-spec", "thesis-fixed"])
def test_aec_api(world_key, connectivity, on_goal):
    aec = swarm_envs.env(world=WORLDS[world_key](), connectivity=connectivity, on_goal=on_goal, max_steps=30)
    api_test(aec, num_cycles=100)


@pytest.mark.parametrize("world_key", ["random-spec", "catalog"])
def test_render(world_key):
    render_test(lambda render_mode=None: swarm_envs.env(world=WORLDS[world_key](), render_mode=render_mode,
                                                         max_steps=20))
    env = make_env(world_key, 8, "stay", render_mode="rgb_array")
    env.reset(seed=1)
    first = env.render()
    assert first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3
    for _ in range(3):
        env.step({a: env.action_space(a).sample() for a in env.agents})
    later = env.render()
    assert later.shape == first.shape and not np.array_equal(later, first)  # robots moved, trails grew


def test_state_api():
    state_test(swarm_envs.env(world=WORLDS["random-spec"](), max_steps=30),
               make_env("random-spec", 8, "stay"), num_cycles=50)


def test_reset_seed_reproduces_generated_worlds():
    env = make_env("random-spec", 8, "stay")
    env.reset(seed=5)
    first = env.world
    env.reset(seed=6)
    assert env.world != first
    env.reset(seed=5)
    assert env.world == first
    other = make_env("random-spec", 8, "stay")
    other.reset(seed=5)
    assert other.world == first


def test_reset_options_world_overrides_the_source():
    env = make_env("random-spec", 8, "stay")
    world = random_world(9, 11, 6, 0.2, seed=99)
    env.reset(seed=0, options={"world": world})
    assert env.world == world


def test_single_robot_env_passes_gymnasium_checker():
    env = gymnasium.make("swarm_envs/SingleRobot-v0")
    check_env(env.unwrapped)
    obs, info = env.reset(seed=3)
    assert env.observation_space.contains(obs) and "action_mask" in info
    again, _ = env.reset(seed=3)
    assert np.array_equal(obs, again)
    env.close()


def test_single_robot_env_renders_offscreen():
    env = gymnasium.make("swarm_envs/SingleRobot-v0", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.shape[2] == 3
