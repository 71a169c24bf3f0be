"""The generators: thesis section 2.2 (eq. 2.1) and uniform random grids; seeded, reproducible."""

import subprocess
import sys

import numpy as np
import pytest

from swarm_envs.planning import connected_components
from swarm_envs.worlds import WorldError, random_world, thesis_world
from swarm_envs.worlds.generators import eq_2_1


def same_bits(a, b):
    return (a.obstacles.tobytes() == b.obstacles.tobytes() and a.starts.tobytes() == b.starts.tobytes()
            and a.goals.tobytes() == b.goals.tobytes() and a.name == b.name)


# -- reproducibility -----------------------------------------------------------------------------

@pytest.mark.parametrize("make", [
    lambda s: thesis_world(10, 20, 5, seed=s),
    lambda s: thesis_world(12, 30, 6, seed=s, connectivity=8, corner_cutting=True),
    lambda s: random_world(16, 16, 8, 0.25, seed=s),
])
def test_seeded_generators_are_reproducible_bit_for_bit(make):
    worlds = [make(s) for s in range(8)]
    again = [make(s) for s in range(8)]
    assert all(same_bits(a, b) for a, b in zip(worlds, again, strict=True))
    assert len(set(worlds)) == 8  # different seeds, different worlds


def test_reproducible_across_processes():
    code = ("from swarm_envs.worlds import thesis_world, random_world;"
            "print(thesis_world(10, 20, 7, seed=11).digest, random_world(20, 20, 12, 0.3, seed=11).digest)")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    out = run.stdout.split()
    assert out == [thesis_world(10, 20, 7, seed=11).digest, random_world(20, 20, 12, 0.3, seed=11).digest]


def test_numpy_integer_seed_equals_python_seed_and_none_records_the_seed():
    assert same_bits(thesis_world(10, 20, 4, seed=np.int64(5)), thesis_world(10, 20, 4, seed=5))
    fresh = thesis_world(10, 20, 4)
    seed = int(fresh.name.rsplit("-s", 1)[1])
    assert same_bits(fresh, thesis_world(10, 20, 4, seed=seed))
    fresh = random_world(8, 8, 3, 0.1)
    seed = int(fresh.name.rsplit("-s", 1)[1])
    assert same_bits(fresh, random_world(8, 8, 3, 0.1, seed=seed))


# -- thesis_world ---------------------------------------------------------------------------------

@pytest.mark.parametrize("rows,cols,n", [(10, 20, 4), (10, 20, 5), (10, 20, 7), (12, 30, 12), (6, 8, 2)])
def test_thesis_world_layout(rows, cols, n):
    for seed in range(30):
        w = thesis_world(rows, cols, n, seed=seed)
        assert w.shape == (rows, cols) and w.n_robots == n
        assert np.all(w.starts[:, 1] == 0) and np.all(w.goals[:, 1] == cols - 1)
        assert len(set(w.starts[:, 0].tolist())) == n and len(set(w.goals[:, 0].tolist())) == n
        assert not w.obstacles[:, 0].any() and not w.obstacles[:, -1].any()
        assert w.n_obstacles > 0
        assert w.unreachable_robots(4) == [] and w.unreachable_robots(8) == []
        assert w.name == f"thesis-{rows}x{cols}-n{n}-s{seed}"


def test_thesis_obstacles_are_uniform_over_the_inner_columns():
    totals = sum(thesis_world(10, 20, 5, seed=s).obstacles.sum(axis=0) for s in range(200))
    inner = totals[1:-1] / totals[1:-1].mean()
    assert np.all(np.abs(inner - 1) < 0.2), inner.round(2)


# Medians and ranges stated in swarm_envs/worlds/generators.py (seeds 0..199, 10 x 20).
DOC_MEDIANS = {
    (4, False): {4: 36, 5: 31, 7: 32},
    (8, True): {4: 52, 5: 55, 7: 41},
}


@pytest.mark.parametrize("connectivity,corner_cutting", list(DOC_MEDIANS))
def test_thesis_obstacle_count_medians_match_the_docstring(connectivity, corner_cutting):
    for n, median in DOC_MEDIANS[(connectivity, corner_cutting)].items():
        counts = [thesis_world(10, 20, n, seed=s, connectivity=connectivity,
                               corner_cutting=corner_cutting).n_obstacles for s in range(200)]
        assert abs(np.median(counts) - median) <= 4, (n, np.median(counts))
        assert min(counts) >= 1 and max(counts) <= 18 * 10


def test_corner_cutting_acceptance_is_looser_and_really_used():
    loose = [thesis_world(10, 20, 4, seed=s, connectivity=8, corner_cutting=True) for s in range(60)]
    assert all(w.unreachable_robots(8, corner_cutting=True) == [] for w in loose)
    # some of these are accepted only because corners may be cut
    assert any(w.unreachable_robots(4) for w in loose)


def test_eq_2_1_values_follow_the_formula():
    rng = np.random.default_rng(0)
    four = {eq_2_1(rng, 10, 20, 4) for _ in range(5000)}
    assert max(four) == 680 and all(v % 10 == 0 for v in four)  # |a-b| * 10 * floor(d/4)
    seven = {eq_2_1(rng, 10, 20, 7) for _ in range(5000)}
    assert seven <= {(k * 40) // 7 for k in range(0, 35)} and 42 not in seven
    zero = np.mean([eq_2_1(rng, 10, 20, 7) == 0 for _ in range(20000)])
    assert abs(zero - (1 - 18 / 19 * 11 / 14)) < 0.02  # P(a = b or d < 7), the docstring's 26 %


@pytest.mark.parametrize("kwargs,message", [
    ({"rows": 5}, "rows >= 6"),
    ({"cols": 2}, "cols >= 3"),
    ({"rows": 30}, "R - 6 <= C - 3"),
    ({"n_robots": 11}, "n_robots=11 > rows=10"),
    ({"n_robots": 0}, "n_robots must be at least 1"),
    ({"rows": 10.0}, "rows must be an integer"),
    ({"seed": -1}, "seed must be a non-negative integer"),
    ({"seed": 1.5}, "seed must be a non-negative integer"),
    ({"connectivity": 6}, "connectivity must be 4 or 8"),
    ({"corner_cutting": 1}, "corner_cutting must be true or false"),
    ({"max_tries": 0}, "max_tries must be at least 1"),
])
def test_thesis_world_rejects_bad_arguments(kwargs, message):
    args = {"rows": 10, "cols": 20, "n_robots": 4, "seed": 0, **kwargs}
    with pytest.raises(WorldError, match=message.replace("(", r"\(")):
        thesis_world(**args)


def test_thesis_world_gives_up_with_a_clear_error():
    # 6 x 5 leaves three inner columns: one draw walls most robots off, so single tries often fail
    failures = 0
    for seed in range(20):
        try:
            thesis_world(6, 5, 2, seed=seed, max_tries=1)
        except WorldError as exc:
            assert str(exc) == (f"thesis-6x5-n2-s{seed}: no world with every goal reachable in 1 tries "
                                f"(4-connected)")
            failures += 1
            thesis_world(6, 5, 2, seed=seed)  # more tries succeed
    assert failures > 0


# -- random_world ---------------------------------------------------------------------------------

@pytest.mark.parametrize("rows,cols,n,density", [(16, 16, 8, 0.2), (9, 11, 6, 0.35), (20, 8, 30, 0.1),
                                                 (4, 4, 16, 0.0)])
def test_random_world_properties(rows, cols, n, density):
    for seed in range(20):
        w = random_world(rows, cols, n, density, seed=seed)
        assert w.shape == (rows, cols) and w.n_robots == n
        assert w.n_obstacles == round(density * rows * cols)
        assert len({tuple(c) for c in w.starts.tolist()}) == n
        assert len({tuple(c) for c in w.goals.tolist()}) == n
        assert not np.any(np.all(w.starts == w.goals, axis=1))
        labels = connected_components(w.obstacles, 4)
        cells = np.concatenate([w.starts, w.goals])
        component = labels[cells[:, 0], cells[:, 1]]
        assert np.all(component == component[0]) and component[0] >= 0
        # the robots live in the largest free component
        sizes = np.bincount(labels[labels >= 0])
        assert sizes[component[0]] == sizes.max()


def test_random_world_density_spreads_over_the_grid():
    totals = sum(random_world(12, 12, 4, 0.3, seed=s).obstacles.astype(int) for s in range(300))
    share = totals / 300
    assert share.mean() == pytest.approx(round(0.3 * 144) / 144)  # exact count every time
    assert share.min() > 0.15 and share.max() < 0.45


@pytest.mark.parametrize("args,message", [
    ((4, 4, 3, 1.0), r"density must be in \[0, 1\)"),
    ((4, 4, 3, -0.1), r"density must be in \[0, 1\)"),
    ((4, 4, 3, True), "density must be a number"),
    ((4, 4, 3, 0.9), "leaves 2 free cells, 3 robots need 3"),
    ((1, 1, 1, 0.0), "leaves 1 free cells, 1 robots need 2"),
    ((4, 0, 3, 0.1), "cols must be at least 1"),
])
def test_random_world_rejects_impossible_arguments(args, message):
    with pytest.raises(WorldError, match=message):
        random_world(*args, seed=0)


def test_random_world_gives_up_when_the_free_space_is_fragmented():
    with pytest.raises(WorldError, match="largest free component stayed smaller than 40 cells in 5 tries"):
        random_world(10, 10, 40, 0.55, seed=0, max_tries=5)
