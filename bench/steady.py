"""The steady state: each side's cost per unit of work as the slope between two sizes, Jason at its best flags.

    python -m bench.steady                                  # W1 W2 W3a W3b, ours only
    python -m bench.steady W3a --jason-jar PATH             # and Jason, under each JVM flag set
    python -m bench.steady W1 --sizes W1=1000000,3000000 --repeat 3

A run's total time holds start-up and, on the JVM, the warm-up of its JIT
compiler; the slope between two sizes, ``(t(n2) - t(n1)) / (n2 - n1)``, drops
both, so it compares what each side costs per count, agent or event once it
runs at full speed. Each measurement is a fresh process (``bench.worker``,
``python -m profeta_lang.cli run`` for the ``.asl`` rows, ``java`` for Jason's),
the fastest of ``--repeat``. Jason runs under each flag set of ``FLAGS``
(its default, C1 only, ParallelGC, SerialGC); its best slope and its default
are both reported, and which flags were best.

Who feeds the work: W1 and W2 are whole programs on both sides. W3a is fed
from the host language on ours (``ours``: Python asserts each event) and from
inside the agent language on ours (``ours_inside``: a goal loop, as Jason's
peer program does it) and on Jason; W3b is queued first on ours and fed from
inside on Jason (its peer program cannot queue from outside). W2's ``ours``
counts are read after the run; ``ours_reporting`` reports each agent's count
to a monitor agent by message, as Jason's agents do. The hand-written floor
(``bench/workloads/floor.py``) is a reference row for W3a and W3b.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from . import jason
from .asl import measure_ours as measure_asl
from .run import machine, run_call

__all__ = ["FLAGS", "SIZES", "main", "slope"]

#: Two sizes a workload, from the issue that asked for this (speed, round three).
SIZES = {"W1": (1_000_000, 3_000_000), "W2": (10_000, 100_000), "W3a": (300_000, 1_000_000),
         "W3b": (300_000, 1_000_000)}
#: Jason's W3b is quadratic in the queued events (bench/README.md): smaller sizes, and its slope is not a constant.
JASON_SIZES = {"W3b": (10_000, 30_000)}
#: The JVM flag sets tried for Jason.
FLAGS = {"default": (), "C1": ("-XX:TieredStopAtLevel=1",), "ParallelGC": ("-XX:+UseParallelGC",),
         "SerialGC": ("-XX:+UseSerialGC",)}
#: What a unit of work is called, for the table.
UNIT = {"W1": "count", "W2": "agent", "W3a": "event", "W3b": "event"}
#: Our rows: (label, worker call without the size, extra args after it).
OURS = {
    "W1": [("ours", ("w1_counting", "ours"), ())],
    "W2": [("ours", ("w2_agents", "ours"), ()), ("ours, reporting by message", ("w2_agents", "ours_reporting"), ())],
    "W3a": [("ours, fed from Python", ("w3_events", "ours"), (0,)),
            ("ours, fed from inside", ("w3_events", "ours_inside"), ()),
            ("hand-written floor", ("floor", "ours"), (0,))],
    "W3b": [("ours, queued first", ("w3_events", "ours"), (1,)), ("hand-written floor", ("floor", "ours"), (1,))],
}
_JASON = {"W1": "w1", "W2": "w2", "W3a": "w3a", "W3b": "w3b"}


def slope(small: tuple[int, float], large: tuple[int, float]) -> float:
    """Seconds per unit between two ``(size, seconds)`` points."""
    (n1, t1), (n2, t2) = small, large
    return (t2 - t1) / (n2 - n1)


def _fastest(measure, repeat: int) -> float:
    return min(measure() for _ in range(repeat))


def _ours(call: tuple, extra: tuple, n: int, repeat: int) -> float:
    return _fastest(lambda: run_call((*call, n, *extra), 1)["seconds"], repeat)


def _asl(name: str, n: int, repeat: int) -> float:
    return _fastest(lambda: _work_s(measure_asl(_JASON[name], n)), repeat)


def _jason(jar: Path, name: str, n: int, flags: tuple, repeat: int) -> float:
    return _fastest(lambda: _work_s(jason.measure(jar, _JASON[name], n, flags=flags)), repeat)


def _work_s(result: dict) -> float:
    """The span a program timed itself (``.nano_time``), else its whole run."""
    return result.get("agent_s", result["seconds"])


def _us(x: float) -> str:
    return f"{x * 1e6:.2f} us"


def run(names: list[str], sizes: dict, jar: Path | None, flags: dict, repeat: int, asl: bool) -> list[dict]:
    """Every row: its label, sizes, the two times and the slope (seconds per unit)."""
    rows = []
    for name in names:
        n1, n2 = sizes[name]
        for label, call, extra in OURS[name]:
            t1, t2 = _ours(call, extra, n1, repeat), _ours(call, extra, n2, repeat)
            rows.append({"workload": name, "side": label, "sizes": (n1, n2), "seconds": (t1, t2),
                         "slope": slope((n1, t1), (n2, t2))})
            print(f"{name} {label}: {_us(rows[-1]['slope'])}/{UNIT[name]}", file=sys.stderr, flush=True)
        if asl:
            t1, t2 = _asl(name, n1, repeat), _asl(name, n2, repeat)
            rows.append({"workload": name, "side": "ours, the .asl peer program", "sizes": (n1, n2),
                         "seconds": (t1, t2), "slope": slope((n1, t1), (n2, t2))})
            print(f"{name} .asl: {_us(rows[-1]['slope'])}/{UNIT[name]}", file=sys.stderr, flush=True)
        if jar is not None:
            j1, j2 = JASON_SIZES.get(name, (n1, n2))
            for flag_name, flag_set in flags.items():
                t1, t2 = _jason(jar, name, j1, flag_set, repeat), _jason(jar, name, j2, flag_set, repeat)
                rows.append({"workload": name, "side": f"Jason ({flag_name})", "flags": list(flag_set),
                             "sizes": (j1, j2), "seconds": (t1, t2), "slope": slope((j1, t1), (j2, t2))})
                print(f"{name} Jason {flag_name}: {_us(rows[-1]['slope'])}/{UNIT[name]}", file=sys.stderr, flush=True)
    return rows


def table(rows: list[dict]) -> str:
    """The rows as a Markdown table, with each of our rows' ratio to Jason's best and default slopes."""
    out = ["| workload | side | sizes | times | per unit (steady) | Jason best / this | Jason default / this |",
           "|---|---|---|---|---|---|---|"]
    for row in rows:
        jasons = [r for r in rows if r["workload"] == row["workload"] and r["side"].startswith("Jason")]
        best = min(jasons, key=lambda r: r["slope"]) if jasons else None
        default = next((r for r in jasons if r["side"] == "Jason (default)"), None)
        ratio = lambda other: f"{other['slope'] / row['slope']:.2f}x" if other and row["slope"] > 0 else "-"  # noqa: E731
        mark = " (best)" if best is row else ""
        out.append(f"| {row['workload']} | {row['side']}{mark} | {row['sizes'][0]:,} / {row['sizes'][1]:,} | "
                   f"{row['seconds'][0]:.3f} / {row['seconds'][1]:.3f} s | {_us(row['slope'])}/{UNIT[row['workload']]} | "
                   f"{ratio(best)} | {ratio(default)} |")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.steady", description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", metavar="NAME", help="workloads (W1 W2 W3a W3b; all by default)")
    parser.add_argument("--sizes", action="append", default=[], metavar="NAME=N1,N2", help="a workload's two sizes")
    parser.add_argument("--jason-jar", default=None, metavar="PATH", help="measure Jason too (or PROFETA_JASON_JAR)")
    parser.add_argument("--flags", default=",".join(FLAGS), metavar="A,B",
                        help=f"Jason's flag sets to try, of {', '.join(FLAGS)} (default: all)")
    parser.add_argument("--asl", action="store_true", help="also the very same .asl peer programs on this engine")
    parser.add_argument("--repeat", type=int, default=1, metavar="R", help="runs a measurement, fastest kept")
    parser.add_argument("--json", default=None, metavar="PATH", help="write the rows and the machine here")
    args = parser.parse_args(argv)
    sizes = dict(SIZES)
    for item in args.sizes:
        key, _, value = item.partition("=")
        try:
            n1, n2 = (int(v.replace("_", "")) for v in value.split(","))
        except ValueError:
            raise SystemExit(f"bench: --sizes takes NAME=N1,N2, got {item!r}") from None
        if key not in SIZES or not 0 < n1 < n2:
            raise SystemExit(f"bench: --sizes {item}: a workload of {', '.join(SIZES)} and two sizes, the smaller first")
        sizes[key] = (n1, n2)
    names = args.names or list(SIZES)
    unknown = [n for n in names if n not in SIZES]
    if unknown:
        raise SystemExit(f"bench: no workload {', '.join(unknown)} here (known: {', '.join(SIZES)})")
    chosen = [f for f in args.flags.split(",") if f]
    if any(f not in FLAGS for f in chosen):
        raise SystemExit(f"bench: --flags takes some of {', '.join(FLAGS)}")
    try:
        jar = jason.find_jar(args.jason_jar)
    except jason.JasonError as problem:
        raise SystemExit(f"bench: {problem}") from None
    rows = run(names, sizes, jar, {f: FLAGS[f] for f in chosen}, args.repeat, args.asl)
    print(table(rows))
    if args.json:
        Path(args.json).write_text(json.dumps({"machine": machine(), "rows": rows}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
