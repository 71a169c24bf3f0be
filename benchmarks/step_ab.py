"""Step time of the working tree against a git revision, both in this one process.

The revision's ``swarm_envs`` is exported (``git archive``) into a temporary directory under
another package name and imported next to the working tree's, and the two environments step
alternately on the same world and the same action dicts, so drift of the machine's speed hits
both alike. Prints medians and the speedup per config:

    python benchmarks/step_ab.py --baseline c99ce22 --configs 64x64,1024x256 --connectivity 4
"""

from __future__ import annotations

import argparse
import importlib
import pathlib
import re
import statistics
import subprocess
import sys
import tempfile
import time
import types

import numpy as np
from env_throughput import DENSITY, NO_LIMIT, OBS_RADIUS, _random_actions  # the same worlds and actions

ROOT = pathlib.Path(__file__).resolve().parent.parent
BASELINE_NAME = "swarm_envs_baseline"


def export_baseline(revision: str, into: pathlib.Path) -> None:
    """``swarm_envs`` at ``revision`` as package ``swarm_envs_baseline`` under ``into``."""
    done = subprocess.run(["git", "-C", str(ROOT), "archive", revision, "swarm_envs"], capture_output=True)
    if done.returncode != 0:
        message = done.stderr.decode(errors="replace").strip()
        print(f"step_ab: --baseline {revision!r}: git archive failed: {message}", file=sys.stderr)
        raise SystemExit(2)
    archive = done.stdout
    subprocess.run(["tar", "-x", "-C", str(into)], input=archive, check=True)
    package = into / BASELINE_NAME
    (into / "swarm_envs").rename(package)
    for path in package.rglob("*.py"):
        path.write_text(re.sub(r"\bswarm_envs\b", BASELINE_NAME, path.read_text()))


def make_env(package, n: int, side: int, connectivity: int):
    world = importlib.import_module(package.__name__ + ".worlds").random_world(side, side, n, DENSITY, seed=0)
    env = package.parallel_env(world=world, connectivity=connectivity, obs_radius=OBS_RADIUS,
                               max_steps=NO_LIMIT, on_goal="stay")
    env.reset(seed=0)
    return env


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--baseline", required=True, help="git revision to compare against, e.g. HEAD~1")
    p.add_argument("--configs", default="8x16,64x64,256x128,1024x256", help="ROBOTSxSIDE, comma-separated")
    p.add_argument("--connectivity", type=int, choices=(4, 8), default=4)
    p.add_argument("--repeats", type=int, default=9)
    p.add_argument("--agent-steps", type=int, default=100_000, help="per repeat and side")
    args = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        export_baseline(args.baseline, pathlib.Path(tmp))
        sys.path.insert(0, tmp)
        sys.path.insert(1, str(ROOT))
        import swarm_envs

        baseline = importlib.import_module(BASELINE_NAME)
        print(f"| robots | grid | baseline {args.baseline} us/step | working tree us/step | speedup |")
        print("|---|---|---|---|---|")
        for item in args.configs.split(","):
            n, side = (int(v) for v in item.split("x"))
            envs = {"baseline": make_env(baseline, n, side, args.connectivity),
                    "new": make_env(swarm_envs, n, side, args.connectivity)}
            steps = max(10, args.agent_steps // n)
            drawer = types.SimpleNamespace(agents=envs["new"].possible_agents,
                                           n_actions=5 if args.connectivity == 4 else 9)
            actions = _random_actions(np.random.default_rng(0), drawer, steps)
            for env in envs.values():  # compile outside the timed loop (the baseline's numba cache is new)
                for a in actions[:3]:
                    env.step(a)
            times = {k: [] for k in envs}
            for _ in range(args.repeats):
                for key, env in envs.items():
                    t0 = time.process_time()
                    for a in actions:
                        if not env.agents:  # small worlds can be solved by chance
                            env.reset(seed=0)
                        env.step(a)
                    times[key].append((time.process_time() - t0) / steps)
            old, new = (statistics.median(times[k]) for k in ("baseline", "new"))
            print(f"| {n} | {side}x{side} | {old * 1e6:.1f} | {new * 1e6:.1f} | {old / new:.2f}x |",
                  flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
