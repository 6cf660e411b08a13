"""The benchmark command runs end to end at toy sizes (bench/README.md).

No timing is asserted: only that every workload runs, does its work
(each workload checks its own outcome) and that the results are written.
"""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_bench_runs_every_workload_at_tiny_sizes(tmp_path: Path) -> None:
    out = tmp_path / "results.json"
    cmd = [sys.executable, "-m", "bench", "--tiny", "--json", str(out)]
    has_peer = importlib.util.find_spec("agentspeak") is not None
    if not has_peer:
        cmd.append("--no-peer")
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.read_text())
    labels = [row["label"] for row in data["rows"]]
    from profeta_lang.agents.zenoh import zenoh_available

    zenoh = ["W9 (Zenoh)"] if zenoh_available() else []
    ros = ["W11"] if importlib.util.find_spec("rclpy") is not None else []  # W11 needs the ros2 extra
    inspect = ["W13"] if importlib.util.find_spec("starlette") and importlib.util.find_spec("uvicorn") else []
    assert labels == ["W1", "W1 (.pfa)", "W2", "W2-large", "W2-system", "W3a", "W3b", "W4", "W5", "W6", "W7", "W8", "W12", *inspect,
                      "W9 (in process)", *zenoh, "W10", *ros]
    assert data["machine"]["python"].split()[-1] == ".".join(map(str, sys.version_info[:3]))
    assert data["machine"]["cpu"]
    for row in data["rows"]:
        assert all(r["seconds"] >= 0 and r["peak_mb"] > 0 for r in row["raw"].values())
        assert row["label"] in proc.stdout  # the table
    if has_peer:
        assert all("peer" in row["raw"] for row in data["rows"] if row["label"] in ("W1", "W2", "W3a", "W3b"))


def test_bench_runs_one_workload_by_name(tmp_path: Path) -> None:
    out = tmp_path / "w7.json"
    proc = subprocess.run(
        [sys.executable, "-m", "bench", "W7", "--size", "W7=12", "--json", str(out)],
        cwd=ROOT, capture_output=True, text=True, timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    rows = json.loads(out.read_text())["rows"]
    assert [r["label"] for r in rows] == ["W7"] and rows[0]["raw"]["ours"]["plans"] == 12


def test_bench_asl_runs_jasons_peer_programs_on_this_engine_at_tiny_sizes() -> None:
    # `python -m bench.asl`: the very same .asl files Jason runs; each checks its own RESULT line.
    proc = subprocess.run([sys.executable, "-m", "bench.asl", "--size", "W1=200", "--size", "W2=5", "--size", "W3a=100",
                           "--size", "W3b=100", "--size", "W12=20"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    rows = [line for line in proc.stdout.splitlines() if line.startswith("| W")]
    assert [row.split(" | ")[0].strip("| ") for row in rows] == ["W1", "W2", "W3a", "W3b", "W12"]


def test_bench_asl_keeps_the_fastest_of_its_repeats_and_refuses_none() -> None:
    proc = subprocess.run([sys.executable, "-m", "bench.asl", "W1", "--size", "W1=200", "--repeat", "2"], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert [line.split(" | ")[:2] for line in proc.stdout.splitlines() if line.startswith("| W")] == [["| W1", "200"]]
    proc = subprocess.run([sys.executable, "-m", "bench.asl", "W1", "--repeat", "0"], cwd=ROOT,
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "--repeat must be at least 1" in proc.stderr, proc.stderr


def test_bench_steady_reports_a_slope_for_each_of_our_rows_at_tiny_sizes(tmp_path: Path) -> None:
    # `python -m bench.steady`: two sizes a workload, the slope between them; the floor and the inside-fed and
    # reporting variants each check their own outcome. No timing asserted.
    out = tmp_path / "steady.json"
    proc = subprocess.run([sys.executable, "-m", "bench.steady", "--sizes", "W1=100,300", "--sizes", "W2=5,15",
                           "--sizes", "W3a=100,300", "--sizes", "W3b=100,300", "--asl", "--json", str(out)],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    rows = json.loads(out.read_text())["rows"]
    assert [(r["workload"], r["side"]) for r in rows] == [
        ("W1", "ours"), ("W1", "ours, the .asl peer program"),
        ("W2", "ours"), ("W2", "ours, reporting by message"), ("W2", "ours, the .asl peer program"),
        ("W3a", "ours, fed from Python"), ("W3a", "ours, fed from inside"), ("W3a", "hand-written floor"),
        ("W3a", "ours, the .asl peer program"),
        ("W3b", "ours, queued first"), ("W3b", "hand-written floor"), ("W3b", "ours, the .asl peer program")]
    assert all(len(r["seconds"]) == 2 and all(t > 0 for t in r["seconds"]) for r in rows)
    assert proc.stdout.count("| W") == len(rows)  # the table
