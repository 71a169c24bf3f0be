"""WorldSpec and spec strings: parsing, defaults, errors, value semantics, sampling."""

import pickle

import pytest

from swarm_envs.worlds import WorldError, WorldSpec, parse_spec, random_world, thesis_world


def test_spec_strings_and_defaults():
    assert parse_spec("thesis") == parse_spec("thesis:") == parse_spec("thesis:rows=10,cols=20,n_robots=4")
    spec = parse_spec(" thesis : rows = 12 , cols=30 ")
    assert spec.params["rows"] == 12 and spec.params["cols"] == 30 and spec.params["n_robots"] == 4
    assert spec.params["connectivity"] == 4 and spec.params["corner_cutting"] is False
    assert spec.shape == (12, 30) and spec.n_robots == 4 and spec.name == "thesis-12x30-n4"
    loose = parse_spec("thesis:connectivity=8,corner_cutting=true")
    assert loose.params["corner_cutting"] is True
    r = parse_spec("random:rows=16,cols=16,n_robots=8,density=0.2")
    assert r.name == "random-16x16-n8-d0.2" and r.params["density"] == 0.2 and r.params["max_tries"] == 100


@pytest.mark.parametrize("text", [
    "thesis", "thesis:n_robots=7", "thesis:rows=12,cols=30,n_robots=6,connectivity=8,corner_cutting=true",
    "random:rows=16,cols=16,n_robots=8,density=0.2", "random:rows=5,cols=7,n_robots=2,density=0,max_tries=3",
])
def test_to_string_round_trip(text):
    spec = parse_spec(text)
    assert parse_spec(spec.to_string()) == spec
    assert spec.to_string() == parse_spec(spec.to_string()).to_string()


@pytest.mark.parametrize("text,message", [
    ("maze:rows=1", "unknown generator 'maze'; expected one of thesis, random"),
    ("random:rows=16,cols=16,n_robots=8", "missing parameter 'density' for generator 'random'"),
    ("random:rows=16,cols=16,n_robots=8,density=0.2,seed=3", "'seed' is not a spec parameter"),
    ("random:rows=16,cols=16,n_robots=8,density=x", "parameter 'density' must be a number, got 'x'"),
    ("random:rows=16,rows=3", "parameter 'rows' given twice"),
    ("random:rows16", "bad part 'rows16': expected key=value"),
    ("random:rows=16,", "bad part '': expected key=value"),
    ("thesis:rows=", "bad part 'rows=': expected key=value"),
    ("thesis:rows=10,foo=1", "unknown parameter 'foo' for generator 'thesis'"),
    ("thesis:corner_cutting=1", "parameter 'corner_cutting' must be true or false, got 1"),
    ("thesis:rows=10.0", "parameter 'rows' must be an integer, got 10.0"),
    ("thesis:rows=3", "thesis world needs rows >= 6"),
    ("thesis:n_robots=20", "n_robots=20 > rows=10"),
    ("random:rows=16,cols=16,n_robots=8,density=1", r"density must be in [0, 1)"),
    ("random:rows=3,cols=3,n_robots=9,density=0.5", "leaves 5 free cells, 9 robots need 9"),
])
def test_bad_spec_strings_name_the_problem(text, message):
    with pytest.raises(WorldError) as err:
        parse_spec(text)
    assert str(err.value).startswith(f"spec {text!r}: ") and message in str(err.value)


def test_spec_construction_errors():
    with pytest.raises(WorldError, match="must be a mapping"):
        WorldSpec("thesis", None)
    with pytest.raises(WorldError, match="unknown generator 'maze'"):
        WorldSpec("maze", {})
    with pytest.raises(WorldError, match="a spec string is required"):
        parse_spec(5)


def test_value_semantics_and_read_only_params():
    a = WorldSpec("thesis", {"n_robots": 5}, name="mine")
    b = parse_spec("thesis:n_robots=5")
    assert a == b and hash(a) == hash(b) and a.name == "mine" and b.name == "thesis-10x20-n5"
    assert a != parse_spec("thesis:n_robots=6")
    with pytest.raises(TypeError):
        a.params["rows"] = 3
    clone = pickle.loads(pickle.dumps(a))
    assert clone == a and clone.name == "mine"
    with pytest.raises(TypeError):
        clone.params["rows"] = 3


def test_sample_is_the_generator_with_the_seed():
    spec = parse_spec("thesis:n_robots=5")
    w = spec.sample(3)
    assert w == thesis_world(10, 20, 5, seed=3) and w.name == "thesis-10x20-n5-s3"
    r = parse_spec("random:rows=9,cols=11,n_robots=6,density=0.2")
    assert r.sample(8) == random_world(9, 11, 6, 0.2, seed=8)
    fresh = spec.sample(None)
    assert fresh == spec.sample(int(fresh.name.rsplit("-s", 1)[1]))
    with pytest.raises(WorldError, match="seed must be a non-negative integer"):
        spec.sample(-1)
