"""The chapter 3 experiment file parses, and bad fields fail at load time naming the field."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[2]
CONFIG = REPO / "configs" / "experiments" / "ch3_search.yaml"


@pytest.fixture(scope="module")
def ch3():
    spec = importlib.util.spec_from_file_location("ch3_search", REPO / "benchmarks" / "ch3_search.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["ch3_search"] = module  # dataclasses look their module up while being created
    spec.loader.exec_module(module)
    return module


def test_shipped_config_loads(ch3):
    cfg = ch3.load_config(CONFIG)
    assert len(cfg.seeds) >= 50 and cfg.a_values == (0.0, 0.2, 0.5, 0.8, 1.0)
    assert {p.planner for p in cfg.planners} == {"dijkstra", "astar", "bidirectional"}
    assert set(cfg.a_worlds) <= {label for label, _ in cfg.worlds}


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d.pop("search"), "missing field 'search'"),
        (lambda d: d.update(colour="red"), "unknown field 'colour'"),
        (lambda d: d["env"].update(connectivity=6), "'env.connectivity' must be 4 or 8"),
        (lambda d: d["env"].update(obs_radius=3), "unknown field env.'obs_radius'"),
        (lambda d: d["search"]["planners"][1].update(planner="rrt"), r"'search.planners\[1\].planner'"),
        (lambda d: d["search"]["planners"][0]["options"].update(queue="fib"),
         r"'search.planners\[0\].options': queue must be one of"),
        (lambda d: d["search"]["planners"][3]["options"].update(heurstic="octile"),
         r"'search.planners\[3\].options'.*heurstic"),
        (lambda d: d["search"]["weights"].update(a=[0.5, 1.5]), "'search.weights.a' must be a list"),
        (lambda d: d["search"]["weights"].update(worlds=["nowhere"]), "'search.weights.worlds' must list"),
        (lambda d: d["seeds"].update(count=0), "'seeds.count' must be an integer >= 1"),
        (lambda d: d["worlds"].append(dict(d["worlds"][0])), "duplicate world name"),
    ],
)
def test_bad_fields_are_named(ch3, edit, message):
    data = yaml.safe_load(CONFIG.read_text())
    edit(data)
    with pytest.raises(ch3.ConfigError, match=message):
        ch3.parse_config(data, "ch3.yaml")
