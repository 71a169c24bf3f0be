"""The throughput benchmark's own logic: repeat pairing, and a real (tiny) run of our side."""

import importlib.util
import json
import pathlib

import pytest

SCRIPT = pathlib.Path(__file__).resolve().parents[2] / "benchmarks" / "env_throughput.py"
spec = importlib.util.spec_from_file_location("env_throughput", SCRIPT)
bench = importlib.util.module_from_spec(spec)
spec.loader.exec_module(bench)


class FakeWorker:
    """Answers like a worker: a fixed seconds-per-step that drifts by round, logging the order."""

    def __init__(self, label, per_step, log):
        self.label, self.per_step, self.log = label, per_step, log
        self.setup = {"rss_after_imports_mib": 1.0}
        self.rounds = 0

    def ask(self, op, **cmd):
        if op == "calibrate":
            return {"seconds_per_step": self.per_step}
        if op == "steps":
            self.log.append(self.label)
            slow = 3.0 if self.rounds == 1 else 1.0  # the machine is 3x slower in round 1, for everyone
            self.rounds += 1
            t = self.per_step * cmd["steps"] * slow
            return {"cpu": t, "wall": t, "steps": cmd["steps"]}
        if op == "reset":
            return {"cpu": 0.01, "wall": 0.005}
        if op == "rss":
            return {"peak_rss_mib": 2.0}
        raise AssertionError(op)


def test_repeats_are_paired_by_round_and_sized_to_the_same_duration():
    log = []
    workers = [FakeWorker("ours-4", 1e-4, log), FakeWorker("pogema-4", 1e-3, log)]
    out = bench.measure(workers, n=8, repeats=3, repeat_seconds=0.5, resets=1, clock="cpu")
    assert log == ["ours-4", "pogema-4", "pogema-4", "ours-4", "ours-4", "pogema-4"]  # order flips
    assert out["ours-4"]["steps_per_repeat"] == 5000 and out["pogema-4"]["steps_per_repeat"] == 500
    # the slow round hits both sides of its pair, so every paired ratio is the true 10x
    assert out["ours-4"]["paired_ratios"] == pytest.approx([10.0, 10.0, 10.0])
    assert "paired_ratios" not in out["pogema-4"]
    assert out["ours-4"]["reset_fresh_cpu_ms"] == pytest.approx(10.0)
    assert out["ours-4"]["reset_fresh_wall_ms"] == pytest.approx(5.0)


def test_a_tiny_run_of_our_side_writes_its_table(tmp_path, capsys):
    out = tmp_path / "t.json"
    code = bench.main(["--configs", "8x16", "--repeats", "2", "--resets", "1", "--repeat-seconds", "0.02",
                       "--no-scaling", "--json", str(out)])
    assert code == 0
    result = json.loads(out.read_text())
    row = result["table"][0]
    assert (row["n"], row["side"]) == (8, 16)
    for label in ("ours-4", "ours-8"):
        r = row["results"][label]
        assert len(r["seconds_per_step_repeats"]) == 2 and r["agent_steps_per_s"] > 0
        assert r["steps_per_repeat"] >= 10 and r["reset_same_ms"] > 0
    printed = capsys.readouterr().out
    assert "| 8 | 16x16 | 4 |" in printed and "| 8 | 16x16 | 8 |" in printed


@pytest.mark.parametrize("args", [["--repeats", "0"], ["--repeat-seconds", "0"], ["--configs", "8by16"]])
def test_bad_arguments_are_named(args, capsys):
    with pytest.raises(SystemExit) as e:
        bench.main(args)
    assert e.value.code == 2
    assert "error:" in capsys.readouterr().err
