"""Run one measurement in this (fresh) process and print its result as one JSON line.

    python -m bench.worker MODULE FUNCTION [INT ...]

``MODULE`` is a module of ``bench.workloads``; ``FUNCTION(*ints)`` returns
a dict with at least ``seconds``. The peak resident memory of the process
(``ru_maxrss``) is added, and the resident memory before the workload ran
(the interpreter and the imports), so the workload's own share is visible.
"""

from __future__ import annotations

import importlib
import json
import resource
import sys


def _rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # Linux: KiB


def main(argv: list[str]) -> int:
    module_name, function, *args = argv
    module = importlib.import_module(f"bench.workloads.{module_name}")
    fn = getattr(module, function)
    if function.startswith("peer"):
        import agentspeak.runtime  # noqa: F401  (imported before the baseline is taken)
    base = _rss_mb()
    result = fn(*(int(a) for a in args))
    result["peak_mb"] = _rss_mb()
    result["base_mb"] = base
    sys.stdout.write(json.dumps(result) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
