"""The very same AgentSpeak files on both engines: Jason's peer programs (``peers/jason/*.asl``) run by this project.

    python -m bench.asl                          # W1, W2, W3a, W3b, W12 as .asl, on this engine
    python -m bench.asl --jason-jar PATH         # and on Jason, side by side
    python -m bench.asl W1 --size W1=20000
    python -m bench.asl W1 W2 --jason-jar PATH --repeat 3   # each side's fastest of three, runs alternated

Each program is copied with its size written in (as :mod:`bench.jason` does for
Jason), run by ``python -m profeta_lang.cli run project.mas2j`` in a fresh
process on the real clock, and its own ``RESULT`` line checked: a run that did
the wrong work fails instead of scoring. The time is the span the program
timed itself with ``.nano_time`` (``agent_s``), so start-up (Python's imports
and the parse here, the JVM there) is left out on both sides; peak memory is
the whole process's. With ``--repeat R`` each side runs R times, the two
sides alternated (the host's speed changes from one minute to the next, and
each side then meets the same minutes), and each side's fastest run is kept;
the peak is the highest of its runs. "vs Jason" is Jason's time over ours
(``3.2x faster``), "peak vs Jason" our peak as a part of Jason's (``1/6.3``).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

from . import jason

__all__ = ["measure_ours", "main"]

#: Default sizes: smaller than Jason's W1/W3 sizes. Measured (bench/RESULTS.md, second round, a loaded host):
#: W1 2.3 s (Jason 2.3 s there, 1.3 s on a quiet host), W2 0.97 s (1.7 s), W3a 0.43 s (0.95 s), W3b 0.54 s (9.3 s).
SIZES = {"W1": 100_000, "W2": 2_000, "W3a": 20_000, "W3b": 20_000, "W12": 1_000}
_PROGRAM = {"W1": "w1", "W2": "w2", "W3a": "w3a", "W3b": "w3b", "W12": "w12"}


def measure_ours(name: str, size: int, timeout: float = jason.TIMEOUT_S) -> dict:
    """Run peer program ``name`` (``w1`` ...) at ``size`` on this engine; the fields :func:`bench.jason.measure` gives."""
    program = jason.PROGRAMS_BY_NAME[name]
    what = f"this engine's {name} (.asl) at {size:,}"
    with tempfile.TemporaryDirectory(prefix=f"bench-asl-{name}-") as tmp:
        mas2j = jason._prepare(program, size, Path(tmp))
        cmd = [sys.executable, "-m", "profeta_lang.cli", "run", mas2j.name]
        wall, status, usage, output = jason._run_process(cmd, Path(tmp), timeout, what)
    fields = jason._result_fields(output)
    expected = {key: str(size) if value is jason.SIZE else value for key, value in program.expects.items()}
    missing = [key for key, value in expected.items() if key not in fields or value not in (jason.ANY, fields[key])]
    if status != 0 or not fields or missing:
        raise jason.JasonError(f"{what} did the wrong work (exit status {status}): got {fields}; "
                               f"its last output:\n{output[-1500:]}")
    result: dict = {"seconds": wall, "peak_mb": usage.ru_maxrss / 1024, "cpu_s": usage.ru_utime + usage.ru_stime}
    if "ns" in fields:
        result["agent_s"] = int(fields.pop("ns")) / 1e9
    result.update(fields)
    return result


def _best(runs: list[dict]) -> tuple[float, float]:
    """The fastest of the runs' times (each the program's own, else the process's) and the highest peak."""
    return min(r.get("agent_s", r["seconds"]) for r in runs), max(r["peak_mb"] for r in runs)


def _versus(theirs: float, ours: float) -> str:
    """How many times faster (or slower) ours ran than Jason: ``3.2x faster``, ``1.1x slower``."""
    if ours <= 0 or theirs <= 0:
        return "-"
    return f"{theirs / ours:.1f}x faster" if theirs >= ours else f"{ours / theirs:.1f}x slower"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench.asl", description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", metavar="NAME", help="workloads (W1 W2 W3a W3b W12; all by default)")
    parser.add_argument("--size", action="append", default=[], metavar="NAME=N", help="a workload's size")
    parser.add_argument("--jason-jar", default=None, metavar="PATH", help="run Jason too, with this jar")
    parser.add_argument("--repeat", type=int, default=1, metavar="R",
                        help="runs a side, alternated with the other's; the fastest kept")
    args = parser.parse_args(argv)
    if args.repeat < 1:
        parser.error("--repeat must be at least 1")
    sizes = dict(SIZES)
    for item in args.size:
        key, _, value = item.partition("=")
        sizes[key] = int(value)
    names = args.names or list(SIZES)
    jar = jason.find_jar(args.jason_jar)
    print("| workload | size | ours (.asl) | peak | Jason | peak | vs Jason | peak vs Jason |")
    print("|---|---|---|---|---|---|---|---|")
    for name in names:
        size = sizes[name]
        ours_runs, their_runs = [], []
        for _ in range(args.repeat):  # (alternated: both sides meet the same minutes of the host)
            ours_runs.append(measure_ours(_PROGRAM[name], size))
            if jar is not None:
                their_runs.append(jason.measure(jar, _PROGRAM[name], size))
        t_ours, peak_ours = _best(ours_runs)
        row = [name, f"{size:,}", f"{t_ours:.3f} s", f"{peak_ours:.0f} MB"]
        if their_runs:
            t_theirs, peak_theirs = _best(their_runs)
            row += [f"{t_theirs:.3f} s", f"{peak_theirs:.0f} MB", _versus(t_theirs, t_ours),
                    f"1/{peak_theirs / peak_ours:.1f}" if peak_ours else "-"]
        else:
            row += ["-", "-", "-", "-"]
        print("| " + " | ".join(row) + " |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
