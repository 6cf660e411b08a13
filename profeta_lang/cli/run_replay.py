"""``profeta run --replay FILE``: the program re-run from a recording, ending as the recorded run did."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ..core.faults import describe
from .commands import (
    EXIT_ABORT,
    EXIT_INTERRUPTED,
    EXIT_LIMIT,
    EXIT_LOAD,
    EXIT_OK,
    EXIT_TERMINATED,
)
from .output import stderr
from .run_common import program_digest

__all__ = ["run_replay"]


def run_replay(args: argparse.Namespace, engine: Any, program: Any, recording: Any, signals: Any) -> int:
    """Load ``program`` into ``engine`` for ``recording`` and replay it; the exit code."""
    from ..replay import ReplayError, prepare_replay, replay

    try:
        prepare_replay(engine, program, recording, sensors=not args.no_sensors)
    except ReplayError as exc:
        stderr(f"profeta: {exc.message}")
        return EXIT_LOAD
    except Exception as exc:
        stderr(f"profeta: {args.file}: loading the program failed: {type(exc).__name__}: {exc}")
        return EXIT_LOAD
    recorded_digest = recording.header.get("source_sha1")
    if recorded_digest and recorded_digest != program_digest(args.file):
        stderr(f"profeta: warning: {args.file} changed since the recording was made; the replay may differ")
    if recording.unrecorded:
        stderr(f"profeta: warning: the recording misses {recording.unrecorded} input(s) or reading(s) "
               "it could not keep; the replay may differ")
    try:
        halted = replay(engine, recording)
    except KeyboardInterrupt:
        return EXIT_INTERRUPTED  # said by cmd_run, with the signal's own code
    except BaseException as exc:  # noqa: BLE001
        stderr(f"profeta: runtime abort: {describe(exc)}")
        return EXIT_ABORT
    sys.stdout.flush()
    if halted:
        return int(engine.exit_status or 0)
    ended = recording.outcome
    stderr(f"profeta: replay: the recording ends after cycle {recording.last_cycle}"
           + (f" (the recorded run: {ended.replace('_', ' ')})" if ended else "")
           + (" (it is cut short)" if recording.truncated else ""))
    if recording.truncated:  # the recorded run went on: like a limit, not like an end
        return EXIT_LIMIT
    # End as the recorded run did, so that scripts see the same exit code.
    return {"cycle_limit": EXIT_LIMIT, "time_limit": EXIT_LIMIT, "interrupted": EXIT_INTERRUPTED,
            "terminated": EXIT_TERMINATED}.get(ended or "", EXIT_OK)
