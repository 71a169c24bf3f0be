"""PettingZoo/Gymnasium conformance of swarm-envs next to POGEMA, with each library's own test utilities.

POGEMA pins old gymnasium/numpy/pydantic, so it cannot share this interpreter: its checks run in a
subprocess (``--pogema-python``) executing this same file with ``--worker pogema``; the worker imports
only what that venv has, never ``swarm_envs``. POGEMA 1.4.0 does not depend on PettingZoo, so a
PettingZoo that matches its gymnasium (1.24.x for gymnasium 0.28) can be put on the worker's path with
``--pogema-path`` (e.g. a ``pip install --target DIR pettingzoo==1.24.3`` folder) without touching the
venv.

Each check reports PASS / FAIL (first line of the error) / N/A; warnings are not errors but are
counted and listed. POGEMA is configured through its own documented entry points (``GridConfig``,
``pogema_v0``, ``Pogema-v0``) with the same map size, robot count, density, view radius and horizon
as ours, so a failure there is the library's, not the harness's.

    python benchmarks/conformance.py --pogema-python /tmp/pogema-venv/bin/python \
        --pogema-path /tmp/conformance-pz
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import traceback
import warnings
from collections.abc import Callable

MARKER = "CONFORMANCE_JSON "
ANSI = re.compile(r"\x1b\[[0-9;]*m")
WORLD = "random:rows=16,cols=16,n_robots=8,density=0.3"
ROWS = [
    ("parallel_api", "parallel_api_test"),
    ("seed_reset", "parallel_seed_test (seed only via reset(seed))"),
    ("seed_config", "parallel_seed_test (seed fixed in constructor)"),
    ("seed_selects", "reset(seed): same seed equal, other seeds differ"),
    ("aec_offered", "AEC form offered by the library"),
    ("api_test", "api_test on AEC form (POGEMA: via pettingzoo parallel_to_aec)"),
    ("render_test", "render_test (all metadata render_modes)"),
    ("rgb_frame", "render() returns HxWx3 uint8 frame"),
    ("check_env", "gymnasium check_env on single-agent env"),
    ("conn8_offered", "8-connectivity as a documented option"),
    ("conn8_diagonal", "8-conn: diagonal move executes"),
    ("conn8_corner", "8-conn: corner cutting past two obstacles refused"),
    ("conn8_api", "8-conn: parallel_api_test"),
]


class NotApplicable(Exception):
    """The check does not apply to this library (reported as N/A with the reason)."""


def run_check(fn: Callable[[], str | None]) -> dict:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            note = fn()
            status, detail = "PASS", note or ""
        except NotApplicable as exc:
            status, detail = "N/A", str(exc)
        except Exception as exc:  # noqa: BLE001 - any failure of the checked library is the result
            lines = str(exc).strip().splitlines()
            first = lines[0] if lines else _failing_line(exc)
            status, detail = "FAIL", f"{type(exc).__name__}: {first}"[:200]
    seen: list[str] = []
    for w in caught:
        text = ANSI.sub("", str(w.message)).strip().splitlines()
        first = f"{w.category.__name__}: {(text[0] if text else '')[:160]}"
        if first not in seen:
            seen.append(first)
    return {"status": status, "detail": detail, "warnings": seen}


def _failing_line(exc: BaseException) -> str:
    """A bare ``assert`` has no message: name the assertion that fired instead."""
    frame = traceback.extract_tb(exc.__traceback__)[-1]
    return f"(no message) `{(frame.line or '').strip()}` at {os.path.basename(frame.filename)}:{frame.lineno}"


def _obs_equal(a: dict, b: dict) -> bool:
    import numpy as np

    return a.keys() == b.keys() and all(np.array_equal(np.asarray(a[k]), np.asarray(b[k])) for k in a)


def _seed_selects(make: Callable[[], object]) -> str:
    first = make().reset(seed=1)[0]
    again = make().reset(seed=1)[0]
    if not _obs_equal(first, again):
        raise AssertionError("two fresh envs reset(seed=1) gave different observations")
    others = [make().reset(seed=s)[0] for s in (2, 3, 4)]
    if all(_obs_equal(first, o) for o in others):
        raise AssertionError("reset(seed=2,3,4) gave the same observations as reset(seed=1)")
    return ""


def _frame(frame) -> str:
    import numpy as np

    if not (isinstance(frame, np.ndarray) and frame.ndim == 3 and frame.shape[2] == 3
            and frame.dtype == np.uint8):
        raise AssertionError(f"render() returned {type(frame).__name__}, not an HxWx3 uint8 array")
    if frame.min() == frame.max():
        raise AssertionError("render() returned a blank frame")
    return f"{frame.shape[0]}x{frame.shape[1]}x3"


def _versions(*names: str) -> dict:
    from importlib.metadata import PackageNotFoundError, version

    out = {"python": sys.version.split()[0]}
    for name in names:
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = "not installed"
    return out


# --------------------------------------------------------------------------------------------- ours
def checks_ours() -> dict:
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    import gymnasium
    import numpy as np
    from gymnasium.utils.env_checker import check_env
    from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test, render_test

    import swarm_envs
    from swarm_envs.actions import action_of_delta
    from swarm_envs.worlds import from_ascii

    def par(**kw):
        return swarm_envs.parallel_env(world=WORLD, connectivity=4, **kw)

    def diag(text: str) -> tuple:
        env = swarm_envs.parallel_env(world=from_ascii(text), connectivity=8)
        env.reset(seed=0)
        se = action_of_delta(1, 1, 8)
        infos = env.step({env.agents[0]: se})[4]
        return tuple(int(v) for v in infos[env.possible_agents[0]]["position"])

    def conn8_offered():
        n = swarm_envs.parallel_env(world=WORLD, connectivity=8).action_space("robot_0").n
        assert n == 9, f"connectivity=8 gave Discrete({n})"
        return "EnvConfig.connectivity=8 -> Discrete(9)"

    def conn8_diagonal():
        pos = diag(".....\n.A...\n.....\n...a.\n.....")
        assert pos == (2, 2), f"SE from (1,1) ended at {pos}"
        return "(1,1) -SE-> (2,2)"

    def conn8_corner():
        pos = diag(".....\n.A#..\n.#...\n...a.\n.....")
        assert pos == (1, 1), f"SE between two obstacles ended at {pos}"
        return "refused (corner_cutting=False default)"

    def no_config_seed():
        raise NotApplicable("worlds are drawn from reset(seed) only; specs reject a seed")

    def check_single():
        env = gymnasium.make("swarm_envs/SingleRobot-v0")
        check_env(env.unwrapped)

    results = {
        "parallel_api": lambda: parallel_api_test(par(), num_cycles=300),
        "seed_reset": lambda: parallel_seed_test(par, num_cycles=300),
        "seed_config": no_config_seed,
        "seed_selects": lambda: _seed_selects(par),
        "aec_offered": lambda: f"swarm_envs.env -> {type(swarm_envs.env(world=WORLD)).__name__}",
        "api_test": lambda: api_test(swarm_envs.env(world=WORLD, connectivity=4), num_cycles=300),
        "render_test": lambda: render_test(
            lambda render_mode=None: swarm_envs.env(world=WORLD, connectivity=4, render_mode=render_mode)),
        "rgb_frame": lambda: _rgb_ours(par(render_mode="rgb_array"), np),
        "check_env": check_single,
        "conn8_offered": conn8_offered,
        "conn8_diagonal": conn8_diagonal,
        "conn8_corner": conn8_corner,
        "conn8_api": lambda: parallel_api_test(
            swarm_envs.parallel_env(world=WORLD, connectivity=8), num_cycles=300),
    }
    out = {key: run_check(fn) for key, fn in results.items()}
    out["_versions"] = _versions("swarm-envs", "pettingzoo", "gymnasium", "numpy")
    return out


def _rgb_ours(env, np) -> str:
    env.reset(seed=0)
    env.step({a: env.action_space(a).sample() for a in env.agents})
    return _frame(env.render())


# ------------------------------------------------------------------------------------------- POGEMA
def checks_pogema() -> dict:
    from pogema import GridConfig, pogema_v0
    from pogema.integrations import pettingzoo as pogema_pz
    from pogema.integrations.make_pogema import make_single_agent_gym

    base = dict(size=16, num_agents=8, density=0.3, obs_radius=5, max_episode_steps=256)
    moves8 = [[0, 0], [-1, 0], [1, 0], [0, -1], [0, 1], [-1, 1], [1, 1], [1, -1], [-1, -1]]

    def par(render_mode="ansi", **kw):
        # PogemaParallel itself: pogema_v0(integration='PettingZoo') returns it but cannot pass render_mode.
        return pogema_pz.PogemaParallel(GridConfig(**{**base, **kw}), render_mode=render_mode)

    def pz():
        try:
            import pettingzoo.test as pzt
            from pettingzoo.utils.conversions import parallel_to_aec
        except ImportError as exc:
            reason = f"pettingzoo not importable in POGEMA's venv ({exc}); see --pogema-path"
            raise NotApplicable(reason) from None
        return pzt, parallel_to_aec

    def aec(render_mode="ansi"):
        return pz()[1](par(render_mode=render_mode))

    def aec_offered():
        names = [n for n in ("env", "raw_env", "PogemaAEC") if hasattr(pogema_pz, n)]
        if not names:
            raise AssertionError("pogema.integrations.pettingzoo offers only parallel_env (no AEC env)")
        return ", ".join(names)

    def rgb_frame():
        modes = pogema_pz.PogemaParallel(GridConfig(**base)).metadata["render_modes"]
        env = par(render_mode="rgb_array")
        env.reset(seed=0)
        try:
            frame = env.render()
        except Exception as exc:
            raise AssertionError(f"render_modes={modes}; render() raised {type(exc).__name__}") from exc
        try:
            return _frame(frame)
        except AssertionError as exc:
            raise AssertionError(f"render_modes={modes}; {exc}") from None

    def check_single():
        from gymnasium.utils.env_checker import check_env

        # The documented single-agent entry ('Pogema-v0' / integration='gymnasium'); it is a Wrapper
        # around the multi-agent env, so env.unwrapped would be the wrong (multi-agent) object.
        env = make_single_agent_gym(GridConfig(width=20, height=10, num_agents=1, density=0.2,
                                               obs_radius=5, max_episode_steps=256))
        check_env(env)

    def conn8_offered():
        fields = sorted(GridConfig.__fields__)
        hits = [f for f in fields if "conn" in f.lower() or "diag" in f.lower()]
        if hits:
            return ", ".join(hits)
        n = pogema_v0(GridConfig(**base, connectivity=8)).action_space.n
        raise AssertionError(f"no connectivity field in GridConfig; connectivity=8 is silently ignored "
                             f"-> Discrete({n})")

    def diag(text: str) -> tuple:
        # POGEMA's maps: lower case = agent start, upper case = its target. MOVES is an undocumented
        # pydantic field; overriding it is the only way to get diagonal actions.
        env = pogema_pz.PogemaParallel(GridConfig(map=text, MOVES=moves8, obs_radius=2,
                                                  max_episode_steps=16))
        env.reset(seed=0)
        assert env.action_space(env.possible_agents[0]).n == 9
        env.step({env.possible_agents[0]: 6})  # MOVES[6] == [1, 1] (south-east)
        return tuple(int(v) for v in env.pogema.unwrapped.get_agents_xy(ignore_borders=True)[0])

    def conn8_diagonal():
        pos = diag(".....\n.a...\n.....\n...A.\n.....")
        assert pos == (2, 2), f"SE from (1,1) ended at {pos}"
        return "only via undocumented GridConfig(MOVES=[...9 moves])"

    def conn8_corner():
        pos = diag(".....\n.a#..\n.#...\n...A.\n.....")
        assert pos == (1, 1), f"SE between two obstacles moved the agent to {pos} (MOVES override)"
        return "MOVES override"

    def conn8_api():
        return pz()[0].parallel_api_test(par(MOVES=moves8), num_cycles=300)

    results = {
        "parallel_api": lambda: pz()[0].parallel_api_test(par(), num_cycles=300),
        "seed_reset": lambda: pz()[0].parallel_seed_test(par, num_cycles=300),
        "seed_config": lambda: pz()[0].parallel_seed_test(lambda: par(seed=42), num_cycles=300),
        "seed_selects": lambda: _seed_selects(par),
        "aec_offered": aec_offered,
        "api_test": lambda: pz()[0].api_test(aec(), num_cycles=300),
        "render_test": lambda: pz()[0].render_test(lambda render_mode="ansi": aec(render_mode)),
        "rgb_frame": rgb_frame,
        "check_env": check_single,
        "conn8_offered": conn8_offered,
        "conn8_diagonal": conn8_diagonal,
        "conn8_corner": conn8_corner,
        "conn8_api": conn8_api,
    }
    out = {key: run_check(fn) for key, fn in results.items()}
    out["_versions"] = _versions("pogema", "pettingzoo", "gymnasium", "numpy", "pydantic")
    return out


# ---------------------------------------------------------------------------------------- reporting
def run_pogema(python: str, extra_path: str | None) -> dict:
    env = dict(os.environ)
    if extra_path:
        env["PYTHONPATH"] = os.pathsep.join(p for p in (extra_path, env.get("PYTHONPATH")) if p)
    proc = subprocess.run([python, os.path.abspath(__file__), "--worker", "pogema"], env=env,
                          capture_output=True, text=True, timeout=900, check=False)
    for line in reversed(proc.stdout.splitlines()):
        if line.startswith(MARKER):
            return json.loads(line[len(MARKER):])
    raise SystemExit(f"POGEMA worker failed (exit {proc.returncode}):\n{proc.stderr[-2000:]}")


def cell(result: dict | None) -> str:
    if result is None:
        return "not run"
    text = result["status"] + (f": {result['detail']}" if result["detail"] else "")
    if result["warnings"]:
        text += f" ({len(result['warnings'])} warning{'s' * (len(result['warnings']) > 1)})"
    return text.replace("|", "\\|")


def table(ours: dict, pogema: dict | None) -> str:
    lines = ["| check | ours | POGEMA |", "|---|---|---|"]
    for key, label in ROWS:
        lines.append(f"| {label} | {cell(ours.get(key))} | {cell((pogema or {}).get(key))} |")
    lines.append("")
    for who, res in (("ours", ours), ("POGEMA", pogema or {})):
        versions = res.get("_versions", {})
        lines.append(f"Versions ({who}): " + ", ".join(f"{k} {v}" for k, v in versions.items()))
    lines.append("")
    lines.append("Warnings (first line of each distinct warning):")
    for who, res in (("ours", ours), ("POGEMA", pogema or {})):
        for key, label in ROWS:
            for w in (res.get(key) or {}).get("warnings", []):
                lines.append(f"- {who} / {label}: {w}".replace("|", "\\|"))
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--pogema-python", help="python of a venv with pogema installed")
    parser.add_argument("--pogema-path", help="extra sys.path entry for the POGEMA worker (pettingzoo)")
    parser.add_argument("--worker", choices=["pogema"], help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker:
        print(MARKER + json.dumps(checks_pogema()), flush=True)
        return 0
    ours = checks_ours()
    pogema = run_pogema(args.pogema_python, args.pogema_path) if args.pogema_python else None
    print(table(ours, pogema))
    return 0


if __name__ == "__main__":
    sys.exit(main())
