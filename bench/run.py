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
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from . import jason

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

Call = tuple  # (module, function, *int args)


@dataclass
class Case:
    """One row of the table: the calls it needs and how to turn their results into the row."""

    workload: str
    label: str
    calls: dict[str, Call]
    summarise: Callable[[dict[str, dict]], dict]
    peer_calls: tuple[str, ...] = ()
    jason_calls: tuple[str, ...] = ()
    repeat: int = 1
    results: dict[str, dict] = field(default_factory=dict)


# ---------------------------------------------------------------- sizes

DEFAULT = {"W1": 1_000_000, "W2": 10_000, "W2L": 100_000, "W3": 100_000, "W4": 100_000, "W5": 100_000, "W6": 1_000, "W7": 10_000, "W8": 1,
           "W9": 100_000, "W10": 1_000, "W11": 2_000}
DEFAULT_PEER = {"W1": 100_000, "W2": 10_000, "W3a": 100_000, "W3b": 10_000}
TINY = {"W1": 200, "W2": 20, "W2L": 40, "W3": 200, "W4": 200, "W5": 200, "W6": 20, "W7": 40, "W8": 1, "W9": 200, "W10": 20, "W11": 20}
TINY_PEER = {"W1": 200, "W2": 20, "W3a": 200, "W3b": 200}
# Jason's W3b is quadratic in the queued events (bench/README.md): 100,000 would
# take a quarter of an hour, so it runs at 10,000 like python-agentspeak's.
DEFAULT_JASON = {"W1": 1_000_000, "W2": 10_000, "W3a": 100_000, "W3b": 10_000}
TINY_JASON = {"W1": 200, "W2": 20, "W3a": 200, "W3b": 200}
JASON_CALLS = ("jason", "jason_startup")
NOT_MEASURED = "not measured"
# W4 and W5 compare a small and a large configuration (the ratio is what counts).
SCALE = {"W4": (10, 10_000), "W5": (10, 100_000)}
TINY_SCALE = {"W4": (10, 100), "W5": (10, 1_000)}


def _n(x: float) -> str:
    return f"{x:,.0f}"


def _s(x: float) -> str:
    return f"{x:.3f} s" if x < 100 else f"{x:.0f} s"


def _mb(r: dict) -> str:
    return f"{r['peak_mb']:.0f} MB"


def jason_work_s(r: dict) -> float | None:
    """Jason's time for a row's work: the run's wall time less the start-up of an empty MAS.

    None when Jason was not measured or a run failed.
    """
    run, startup = r.get("jason"), r.get("jason_startup")
    if not run or not startup or "error" in run or "error" in startup:
        return None
    return max(run["seconds"] - startup["seconds"], 1e-3)


def _jason_cells(r: dict, ours_s: float, n: int, jn: int, text: Callable[[float, dict], str]) -> dict:
    """The Jason cells of a row: ``text(work seconds, run)``, the ratio per unit of work and the peak.

    The ratio is Jason's time per unit (count, agent, event) over ours, so it
    compares like with like when the two sizes differ.
    """
    if "jason" not in r:
        return {"jason": NOT_MEASURED}
    work = jason_work_s(r)
    if work is None:
        return {"jason": "failed (see results.json)"}
    run = r["jason"]
    return {
        "jason": text(work, run),
        "jason_ratio": f"{work * n / jn / ours_s:.1f}x",
        "jason_peak": _mb(run),
        "jason_factor": work * n / jn / ours_s,
    }


def _jason_calls(program: str, size: int) -> dict[str, Call]:
    return {"jason": ("jason", program, size), "jason_startup": ("jason", "startup")}


def build_cases(sizes: dict, peer_sizes: dict, scale: dict, jason_sizes: dict | None = None) -> list[Case]:
    """Every case, in table order."""
    cases: list[Case] = []
    jason_sizes = jason_sizes or DEFAULT_JASON

    # W1 -------------------------------------------------------------------
    n, pn, jn = sizes["W1"], peer_sizes["W1"], jason_sizes["W1"]

    def w1_jason(work: float, run: dict, n: int = n, jn: int = jn) -> str:
        return _s(work) + (f" for {_n(jn)}" if jn != n else "")

    def w1(n: int = n, pn: int = pn, jn: int = jn) -> Callable[[dict], dict]:
        def summarise(r: dict) -> dict:
            ours = r["ours"]
            row = {
                "size": f"{_n(n)} counts",
                "ours": _s(ours["seconds"]),
                "peak": _mb(ours),
                "target": ">= 4x Jason (< 1.5 s without it), >= 12x python-agentspeak, peak < 60 MB",
            }
            met = ours["peak_mb"] < 60
            row.update(_jason_cells(r, ours["seconds"], n, jn, w1_jason))
            # Issue 15: at least 4x Jason measured in the same run; without Jason, its 1.5 s on this machine.
            met = met and (row["jason_factor"] >= 4 if "jason_factor" in row else ours["seconds"] < 1.5)
            peer = r.get("peer")
            if peer:
                scaled = peer["seconds"] * n / pn
                ratio = scaled / ours["seconds"]
                row["peer"] = _s(peer["seconds"]) + (f" for {_n(pn)} ({_s(scaled)} scaled)" if pn != n else "")
                row["peer_peak"] = _mb(peer)
                row["ratio"] = f"{ratio:.1f}x"
                met = met and ratio >= 12
            row["met"] = met
            return row

        return summarise

    w1_calls = {"ours": ("w1_counting", "ours", n), "peer": ("w1_counting", "peer", pn), **_jason_calls("w1", jn)}
    cases.append(Case("W1", "W1", w1_calls, w1(), ("peer",), JASON_CALLS))
    pfa_calls = {"ours": ("w1_counting", "ours_pfa", n), **_jason_calls("w1", jn)}
    cases.append(Case("W1", "W1 (.pfa)", pfa_calls, w1(), (), JASON_CALLS))

    # W2 -------------------------------------------------------------------
    n, pn, jn = sizes["W2"], peer_sizes["W2"], jason_sizes["W2"]

    def w2_jason(work: float, run: dict, n: int = n, jn: int = jn) -> str:
        # The monitor's clock covers the run; the rest, parsing and cloning the agents, is the build.
        text = f"{_s(work)} ({work - run['agent_s']:.2f} build + {run['agent_s']:.2f} run)"
        return text + (f" for {_n(jn)}" if jn != n else "")

    def w2(r: dict, n: int = n, pn: int = pn, jn: int = jn) -> dict:
        ours = r["ours"]
        row = {
            "size": f"{_n(n)} agents x 5 counts",
            "ours": f"{_s(ours['seconds'])} ({ours['build_s']:.2f} build + {ours['run_s']:.2f} run)",
            "peak": _mb(ours),
            "target": ">= 10x python-agentspeak, >= 20x Jason",
            "met": None,
            **_jason_cells(r, ours["seconds"], n, jn, w2_jason),
        }
        if "jason_factor" in row:
            row["met"] = row["jason_factor"] >= 20
        peer = r.get("peer")
        if peer:
            scaled = peer["seconds"] * n / pn
            ratio = scaled / ours["seconds"]
            row["peer"] = f"{_s(peer['seconds'])} ({peer['build_s']:.2f} build + {peer['run_s']:.2f} run)"
            if pn != n:
                row["peer"] += f" for {_n(pn)}"
            row["peer_peak"] = _mb(peer)
            row["ratio"] = f"{ratio:.1f}x"
            row["met"] = ratio >= 10 and row["met"] is not False
        return row

    w2_calls = {"ours": ("w2_agents", "ours", n), "peer": ("w2_agents", "peer", pn), **_jason_calls("w2", jn)}
    cases.append(Case("W2", "W2", w2_calls, w2, ("peer",), JASON_CALLS))

    # W2-large: the same work at 100,000 agents, ours only (the peers take minutes and gigabytes).
    n = sizes["W2L"]

    def w2_large(r: dict, n: int = n) -> dict:
        ours = r["ours"]
        per_agent = (ours["peak_mb"] - ours["base_mb"]) * 1024 / n
        return {
            "size": f"{_n(n)} agents x 5 counts",
            "ours": f"{_s(ours['seconds'])} ({ours['build_s']:.2f} build + {ours['run_s']:.2f} run)",
            "peak": f"{_mb(ours)} ({per_agent:.1f} KB/agent)",
            "target": "< 8 s, peak < 1 GB",
            "met": ours["seconds"] < 8 and ours["peak_mb"] < 1024,
        }

    cases.append(Case("W2", "W2-large", {"ours": ("w2_agents", "ours", n)}, w2_large))

    # W3 -------------------------------------------------------------------
    n = sizes["W3"]
    for variant, queued, how in (("a", 0, "fed one at a time"), ("b", 1, "all queued first")):
        pn, jn = peer_sizes["W3" + variant], jason_sizes["W3" + variant]

        def w3_jason(work: float, run: dict, n: int = n, jn: int = jn) -> str:
            return f"{_s(work)} = {_n(jn / work)} events/s" + (f" ({_n(jn)} events)" if jn != n else "")

        def w3(r: dict, n: int = n, pn: int = pn, jn: int = jn, how: str = how, w3_jason: Callable = w3_jason) -> dict:
            ours = r["ours"]
            row = {
                "size": f"{_n(n)} events, {how}",
                "ours": f"{_s(ours['seconds'])} = {_n(ours['events_per_s'])} events/s",
                "peak": _mb(ours),
                "target": ">= 600,000 events/s",
                "met": ours["events_per_s"] >= 600_000,
                **_jason_cells(r, ours["seconds"], n, jn, w3_jason),
            }
            peer = r.get("peer")
            if peer:
                row["peer"] = f"{_n(peer['events_per_s'])} events/s" + (f" ({_n(pn)} events)" if pn != n else "")
                row["peer_peak"] = _mb(peer)
                row["ratio"] = f"{ours['events_per_s'] / peer['events_per_s']:.1f}x"
            return row

        calls = {"ours": ("w3_events", "ours", n, queued), "peer": ("w3_events", "peer", pn, queued), **_jason_calls("w3" + variant, jn)}
        cases.append(Case("W3", "W3" + variant, calls, w3, ("peer",), JASON_CALLS))

    # W4, W5 ---------------------------------------------------------------
    for name, function, what in (("W4", "plans", "plans"), ("W5", "beliefs", "unrelated beliefs")):
        n = sizes[name]
        small, big = scale[name]

        def scaling(r: dict, n: int = n, small: int = small, big: int = big, what: str = what) -> dict:
            a, b = r["small"], r["big"]
            ratio = b["us_per_event"] / a["us_per_event"]
            return {
                "size": f"{_n(n)} events; {_n(small)} vs {_n(big)} {what}",
                "ours": f"{a['us_per_event']:.2f} vs {b['us_per_event']:.2f} us/event",
                "peak": f"{a['peak_mb']:.0f} / {b['peak_mb']:.0f} MB",
                "ratio": f"{ratio:.2f} (large / small)",
                "target": "ratio < 1.3",
                "met": ratio < 1.3,
            }

        calls = {"small": ("w4_w5_scaling", function, n, small), "big": ("w4_w5_scaling", function, n, big)}
        cases.append(Case(name, name, calls, scaling, repeat=3))

    # W6 -------------------------------------------------------------------
    n = sizes["W6"]

    def w6(r: dict, n: int = n) -> dict:
        ours = r["ours"]
        return {
            "size": f"{_n(n)} readings, 2 ms apart",
            "ours": f"median {ours['median_us']:.0f} us, p99 {ours['p99_us']:.0f} us, max {ours['max_us']:.0f} us",
            "peak": _mb(ours),
            "target": "median < 100 us, p99 < 1 ms",
            "met": ours["median_us"] < 100 and ours["p99_us"] < 1000,
        }

    cases.append(Case("W6", "W6", {"ours": ("w6_latency", "ours", n)}, w6))

    # W7 -------------------------------------------------------------------
    n = sizes["W7"]

    def w7(r: dict, n: int = n) -> dict:
        ours = r["ours"]
        return {
            "size": f"{_n(n)} plans ({_n(ours['lines'])} lines)",
            "ours": _s(ours["seconds"]),
            "peak": _mb(ours),
            "target": "< 1 s",
            "met": ours["seconds"] < 1,
        }

    cases.append(Case("W7", "W7", {"ours": ("w7_compile", "ours", n)}, w7))

    # W8 -------------------------------------------------------------------
    def w8(r: dict) -> dict:
        ours = r["ours"]
        return {
            "size": f"default scenario, {_n(ours['cycles'])} cycles, {ours['virtual_s']:.0f} s simulated",
            "ours": f"{_s(ours['seconds'])} ({ours['run_s']:.2f} run) = {_n(ours['cycles_per_s'])} cycles/s",
            "peak": _mb(ours),
            "target": "report",
            "met": None,
        }

    cases.append(Case("W8", "W8", {"ours": ("w8_forklift", "ours", sizes["W8"])}, w8))
    cases.extend(_message_cases(sizes))
    cases.extend(_ros_cases(sizes))
    return cases


def _ros_cases(sizes: dict) -> list[Case]:
    """W11 (a ROS 2 message to the first action and back as a reply, two processes); needs the ros2 extra."""
    import importlib.util

    if importlib.util.find_spec("rclpy") is None:
        return []

    def w11(r: dict) -> dict:
        o = r["ours"]
        lost = o["sent"] - o["received"]
        return {
            "size": f"{_n(o['sent'])} messages at {_n(o['rate'])}/s, two processes",
            "ours": f"to first action: median {o['first_median_us']:.0f} us, p99 {o['first_p99_us']:.0f} us; "
                    f"reply back: median {o['trip_median_us']:.0f} us, p99 {o['trip_p99_us']:.0f} us; {lost} lost",
            "peak": _mb(o),
            "target": "reply median < 1 ms, p99 < 5 ms, none lost",
            "met": o["trip_median_us"] < 1000 and o["trip_p99_us"] < 5000 and lost == 0,
        }

    return [Case("W11", "W11", {"ours": ("w11_ros2", "ours", sizes.get("W11", 2000))}, w11)]


def _message_cases(sizes: dict) -> list[Case]:
    """W9 (round trips in one process and over Zenoh) and W10 (a thousand agents on the bus)."""
    from profeta_lang.agents.zenoh import zenoh_available

    n = sizes.get("W9", 100_000)

    def w9(r: dict, n: int = n) -> dict:
        ours = r["ours"]
        return {"size": f"{_n(n)} round trips, 2 agents, one process", "ours": f"{_n(ours['round_trips_per_s'])} round trips/s",
                "peak": _mb(ours), "target": ">= 100,000 round trips/s", "met": ours["round_trips_per_s"] >= 100_000}

    cases = [Case("W9", "W9 (in process)", {"ours": ("w9_w10_messages", "in_process", n)}, w9)]
    if zenoh_available():
        zn = max(100, n // 50)

        def w9z(r: dict, zn: int = zn) -> dict:
            ours = r["ours"]
            return {"size": f"{_n(zn)} round trips + {_n(ours['burst'])} one way, 2 processes",
                    "ours": f"median {ours['median_us']:.0f} us, p99 {ours['p99_us']:.0f} us; {_n(ours['burst_per_s'])} msg/s",
                    "peak": _mb(ours), "target": "median <= 400 us, >= 20,000 msg/s one way",
                    "met": ours["median_us"] <= 400 and ours["burst_per_s"] >= 20_000}

        cases.append(Case("W9", "W9 (Zenoh)", {"ours": ("w9_w10_messages", "zenoh", zn, max(1000, n // 5))}, w9z))
    agents = sizes.get("W10", 1_000)

    def w10(r: dict, agents: int = agents) -> dict:
        ours = r["ours"]
        return {"size": f"{_n(agents)} agents x 100 messages", "ours": f"{_s(ours['seconds'])} ({ours['build_s']:.2f} build + "
                f"{ours['run_s']:.2f} run)", "peak": _mb(ours), "target": "< 5 s", "met": ours["seconds"] < 5}

    cases.append(Case("W10", "W10", {"ours": ("w9_w10_messages", "fleet", agents)}, w10))
    return cases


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


COLUMNS = (
    ("label", "workload"),
    ("size", "size"),
    ("ours", "ours"),
    ("peer", "python-agentspeak"),
    ("ratio", "ratio"),
    ("peak", "peak memory (ours)"),
    ("peer_peak", "peak (peer)"),
    ("jason", "Jason 3.3"),
    ("jason_ratio", "vs Jason"),
    ("jason_peak", "peak (Jason)"),
    ("target", "target"),
    ("met", "met"),
)


def table(rows: list[dict]) -> str:
    """The rows as a Markdown table (readable as plain text too)."""

    def cell(row: dict, key: str) -> str:
        value = row.get(key)
        if key == "met":
            return {True: "yes", False: "NO", None: "-"}[value]
        return "-" if value is None else str(value)

    head = [title for _, title in COLUMNS]
    body = [[cell(row, key) for key, _ in COLUMNS] for row in rows]
    widths = [max(len(r[i]) for r in [head, *body]) for i in range(len(head))]
    lines = ["| " + " | ".join(h.ljust(w) for h, w in zip(head, widths)) + " |"]
    lines.append("|" + "|".join("-" * (w + 2) for w in widths) + "|")
    lines += ["| " + " | ".join(c.ljust(w) for c, w in zip(r, widths)) + " |" for r in body]
    return "\n".join(lines)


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
    parser.add_argument("workloads", nargs="*", metavar="NAME", help="workloads to run (W1 .. W11; W2-large, W3a, W3b); all by default")
    parser.add_argument("--size", action="append", default=[], metavar="NAME=N", help="our size for a workload (W4/W5: events; W2L: W2-large's agents)")
    parser.add_argument("--peer-size", action="append", default=[], metavar="NAME=N", help="python-agentspeak's size (W1, W2, W3a, W3b)")
    parser.add_argument("--tiny", action="store_true", help="toy sizes, to check that everything runs")
    parser.add_argument("--no-peer", action="store_true", help="skip python-agentspeak")
    parser.add_argument(
        "--jason-jar", default=None, metavar="PATH",
        help=f"measure Jason too, with this jar (Jason {jason.EXPECTED_VERSION} built from source, Java 17; default: ${jason.ENV_VAR})",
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
        raise SystemExit(f"bench: no workload {', '.join(sorted(unknown))} (known: W1 .. W11, W2-large, W3a, W3b)")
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
