"""The benchmark command: run the workloads, print the table, write the JSON.

    python -m bench                       # every workload at its default size
    python -m bench W1 W3                 # some of them, by name
    python -m bench W1 --size W1=100000 --peer-size W1=10000
    python -m bench --tiny                # everything at toy sizes (the smoke test)
    python -m bench --no-peer             # ours only
    python -m bench --jason-jar PATH      # Jason too (or PROFETA_JASON_JAR=PATH)

Every measurement runs in a fresh interpreter (``bench.worker``), so that
peak memory is the measured work's own and one run cannot warm the next;
every Jason measurement is a fresh ``java`` process (``bench.jason``).
See ``bench/README.md`` for what each workload does and its target.
The rows (each workload's calls, sizes and target) are :mod:`bench.cases`,
the table they make :mod:`bench.table`; this module runs them.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
from pathlib import Path

from . import jason
from .cases import (
    DEFAULT,
    DEFAULT_JASON,
    DEFAULT_PEER,
    SCALE,
    TINY,
    TINY_JASON,
    TINY_PEER,
    TINY_SCALE,
    Call,
    build_cases,
)
from .table import table

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


# ---------------------------------------------------------------- running


def run_jason_call(call: Call, repeat: int, jar: Path, timeout: float) -> dict:
    """Run Jason's ``call`` ``repeat`` times, each a fresh ``java``; the fastest result.

    A failed run does not stop the bench: its row says so and the result
    holds the reason (``error``), which is printed too.
    """
    best: dict | None = None
    for _ in range(repeat):
        try:
            result = jason.measure(jar, *call[1:], timeout=timeout)
        except jason.JasonError as failure:
            print(f"bench: {failure}", file=sys.stderr, flush=True)
            return {"error": str(failure)}
        if best is None or result["seconds"] < best["seconds"]:
            best = result
    assert best is not None
    return best


def run_call(call: Call, repeat: int) -> dict:
    """Run ``call`` ``repeat`` times, each in a fresh interpreter; the fastest result."""
    best: dict | None = None
    for _ in range(repeat):
        cmd = [sys.executable, "-m", "bench.worker", call[0], call[1], *(str(a) for a in call[2:])]
        proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd[2:])} failed:\n{proc.stderr[-3000:]}")
        result = json.loads(proc.stdout.strip().splitlines()[-1])
        if best is None or result["seconds"] < best["seconds"]:
            best = result
    assert best is not None
    return best


def machine() -> dict:
    """What the numbers were measured on."""
    from importlib import metadata

    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    versions = {}
    for dist in ("profeta_lang", "agentspeak", "lark"):
        try:
            versions[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            versions[dist] = None
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()
    except OSError:
        commit = ""
    return {
        "python": f"{platform.python_implementation()} {platform.python_version()}",
        "platform": platform.platform(),
        "cpu": cpu,
        "cpus": os.cpu_count(),
        "versions": versions,
        "commit": commit or None,
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
    }


def _parse_sizes(items: list[str], option: str) -> dict[str, int]:
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep or not value.replace("_", "").isdigit():
            raise SystemExit(f"bench: {option} takes NAME=NUMBER, got {item!r}")
        out[name.upper()] = int(value.replace("_", ""))
    return out


def main(argv: list[str] | None = None) -> int:
    """The benchmark command (``python -m bench --help``)."""
    parser = argparse.ArgumentParser(prog="python -m bench", description=__doc__.split("\n\n")[0])
    parser.add_argument("workloads", nargs="*", metavar="NAME", help="workloads to run (W1 .. W12; W2-large, W2-system, W3a, W3b); all by default")
    parser.add_argument("--size", action="append", default=[], metavar="NAME=N", help="our size for a workload (W4/W5: events; W2L: W2-large's agents; W2S: W2-system's)")
    parser.add_argument("--peer-size", action="append", default=[], metavar="NAME=N", help="python-agentspeak's size (W1, W2, W3a, W3b)")
    parser.add_argument("--tiny", action="store_true", help="toy sizes, to check that everything runs")
    parser.add_argument("--no-peer", action="store_true", help="skip python-agentspeak")
    parser.add_argument(
        "--jason-jar", default=None, metavar="PATH",
        help=f"measure Jason too, with this jar (Jason {jason.EXPECTED_VERSION} built from source, Java 21 or newer; default: ${jason.ENV_VAR})",
    )
    parser.add_argument("--jason-size", action="append", default=[], metavar="NAME=N", help="Jason's size (W1, W2, W3a, W3b)")
    parser.add_argument("--jason-timeout", type=float, default=jason.TIMEOUT_S, metavar="S", help="seconds before a Jason run is stopped as failed (default %(default)s)")
    parser.add_argument("--repeat", type=int, default=None, metavar="R", help="runs per measurement, fastest kept (default 1; W4, W5: 3)")
    parser.add_argument("--json", default=str(HERE / "results.json"), metavar="PATH", help="where to write the results (default bench/results.json)")
    args = parser.parse_args(argv)

    sizes = dict(TINY if args.tiny else DEFAULT)
    peer_sizes = dict(TINY_PEER if args.tiny else DEFAULT_PEER)
    sizes.update(_parse_sizes(args.size, "--size"))
    for name, value in _parse_sizes(args.peer_size, "--peer-size").items():
        if name == "W3":
            peer_sizes["W3A"] = peer_sizes["W3B"] = value
        peer_sizes[name] = value
    peer_sizes = {k if k[:2] != "W3" else "W3" + k[2:].lower(): v for k, v in peer_sizes.items()}
    jason_sizes = dict(TINY_JASON if args.tiny else DEFAULT_JASON)
    for name, value in _parse_sizes(args.jason_size, "--jason-size").items():
        for key in (["W3a", "W3b"] if name == "W3" else [name[:2] + name[2:].lower()]):
            jason_sizes[key] = value
    try:
        jar = jason.find_jar(args.jason_jar)
    except jason.JasonError as problem:
        raise SystemExit(f"bench: {problem}")
    cases = build_cases(sizes, peer_sizes, TINY_SCALE if args.tiny else SCALE, jason_sizes)

    wanted = {w.upper() for w in args.workloads}
    known = {c.workload.upper() for c in cases} | {c.label.upper() for c in cases}
    unknown = wanted - known
    if unknown:
        raise SystemExit(f"bench: no workload {', '.join(sorted(unknown))} (known: W1 .. W12, W2-large, W2-system, W3a, W3b)")
    if wanted:
        cases = [c for c in cases if c.workload.upper() in wanted or c.label.upper() in wanted]

    info = machine()
    if jar is not None:
        info["jason"] = {"jar": str(jar), "java": jason.java_version()}
    print(f"# {info['python']} on {info['cpu']} ({info['cpus']} CPUs), {info['platform']}; profeta_lang {info['commit'] or ''}", flush=True)
    rows = []
    measured: dict[Call, dict] = {}  # Jason's W1 and start-up serve several rows; each is measured once
    for case in cases:
        for name, call in case.calls.items():
            if args.no_peer and name in case.peer_calls:
                continue
            repeat = args.repeat if args.repeat is not None else case.repeat
            if name in case.jason_calls:
                if jar is None:
                    continue
                if call not in measured:
                    measured[call] = run_jason_call(call, repeat, jar, args.jason_timeout)
                case.results[name] = measured[call]
                continue
            case.results[name] = run_call(call, repeat)
        row = {"label": case.label, "workload": case.workload, **case.summarise(case.results)}
        row["raw"] = case.results
        rows.append(row)
        print(f"{case.label}: {row['ours']}" + (f"  |  peer {row['peer']}" if row.get("peer") else ""), file=sys.stderr, flush=True)

    print(table(rows))
    startup = measured.get(("jason", "startup"))
    if startup and "error" not in startup:
        info["jason"].update(version=startup["version"], startup_s=startup["seconds"])
        print(
            f"\nJason {startup['version']} ({info['jason']['java']}): each time is the run's wall time less "
            f"{startup['seconds']:.2f} s, the start-up of an empty MAS; peak memory is the java process's."
        )
        if startup["version"] != jason.EXPECTED_VERSION:
            print(f"note: the jar reports Jason {startup['version']}, not {jason.EXPECTED_VERSION}", file=sys.stderr)
    command = "python -m bench " + " ".join(argv if argv is not None else sys.argv[1:])
    Path(args.json).write_text(json.dumps({"command": command.strip(), "machine": info, "rows": rows}, indent=2) + "\n")
    print(f"\nresults written to {args.json}")
    return 0
