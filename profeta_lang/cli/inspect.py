"""``profeta inspect RECORDING PROGRAM``: the inspector's page over a recorded run (docs/inspector.md).

The recording (``profeta run --record``) is replayed to its end on virtual
time, every cycle kept, and the page serves it with a timeline over the
whole run, from cycle 1, until Ctrl-C.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from .commands import EXIT_LOAD, EXIT_OK, EXIT_USAGE, command
from .output import stderr
from .run_inspect import DEFAULT_PORT, inspect_address, inspector_missing, is_loopback, linger

__all__ = ["cmd_inspect"]


def _configure_inspect(p: argparse.ArgumentParser) -> None:
    p.add_argument("recording", metavar="RECORDING", help="a recording made with profeta run --record FILE")
    p.add_argument("file", metavar="FILE.pfa", help="the program the recording was made with")
    p.add_argument("--at", metavar="[HOST:]PORT", default=str(DEFAULT_PORT),
                   help=f"where to serve the page (default 127.0.0.1:{DEFAULT_PORT}; PORT 0: any free port)")
    p.add_argument("--token", metavar="TOKEN", default=None,
                   help="answer only requests that carry TOKEN (required for a HOST other than loopback)")
    p.add_argument("--no-sensors", action="store_true",
                   help="do not build the program's sensors for the replay (as profeta run --replay --no-sensors)")
    p.add_argument("-q", "--quiet", action="store_true", help="no warnings, only errors, on stderr")


@command("inspect", "serve the inspector's page over a recorded run (--record), with a timeline of every cycle",
         _configure_inspect)
def cmd_inspect(args: argparse.Namespace) -> int:
    from ..launch.signals import SignalStop

    where = inspect_address(args.at)
    if isinstance(where, str):
        stderr(f"profeta: {where.replace('--inspect', '--at')}")
        return EXIT_USAGE
    host, port = where
    if not is_loopback(host) and not args.token:
        stderr(f"profeta: --at {args.at}: a page served beyond this machine needs --token TOKEN")
        return EXIT_USAGE
    for path in (args.recording, args.file):
        if not Path(path).is_file():
            stderr(f"profeta: no such file: {path}")
            return EXIT_LOAD
    if inspector_missing():
        return EXIT_USAGE
    from ..inspect import inspect_recording
    from ..inspect.server import InspectError, serve
    from ..replay import ReplayError

    try:
        inspector = inspect_recording(args.recording, args.file, sensors=not args.no_sensors)
    except ReplayError as exc:
        stderr(f"profeta: {exc.message}")
        return EXIT_LOAD
    if not args.quiet:
        for warning in (inspector.recording or {}).get("warnings", ()):
            stderr(f"profeta: warning: {warning}")
    try:
        served = serve(inspector, host=host, port=port, token=args.token)
    except InspectError as exc:
        inspector.close()
        stderr(f"profeta: {exc}")
        return EXIT_USAGE
    try:
        with SignalStop(_Nothing()) as signals:  # (nothing runs: a signal only ends the serving)
            stderr(f"profeta: inspector at {served.url}")
            linger(served.url, inspector.overview().get("ended") or "replayed", signals)
    finally:
        served.close()
        inspector.close()
    return EXIT_OK


class _Nothing:
    """What :class:`~profeta_lang.launch.signals.SignalStop` stops when nothing runs: nothing."""

    def interrupt(self, frame: object = None) -> None:
        pass
