"""``profeta router FLEET_FILE``: the fleet's Zenoh router, with logins and access control; ``--certs DIR`` makes TLS certificates.

It prints one line when it listens, then runs until Ctrl-C or SIGTERM (exit
130 or 143). A mistake in the fleet file is ``file:line:col: error: ...`` with
the line and a caret; see docs/messages.md, "Running a fleet on several machines".
"""

from __future__ import annotations

import argparse
import signal
import time
from typing import Any

from ..core.report import render
from .commands import EXIT_INTERRUPTED, EXIT_LOAD, EXIT_OK, EXIT_TERMINATED, EXIT_USAGE, command
from .output import stderr

__all__ = ["cmd_router"]


def _configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("fleet_file", metavar="FLEET_FILE", help="the fleet file (TOML): fleet name, endpoints, agents")
    p.add_argument("--certs", default=None, metavar="DIR",
                   help="instead of running: write a CA, the router's certificate and one per agent into DIR "
                        "(mutual TLS; an existing ca.pem/ca.key there is reused)")
    p.add_argument("--host", action="append", default=[], metavar="NAME",
                   help="with --certs: a host name or address the router's certificate is valid for "
                        "(repeatable; localhost and 127.0.0.1 always)")


@command("router", "run a fleet's Zenoh router: agents join it with --router, each may speak only as itself", _configure)
def cmd_router(args: argparse.Namespace) -> int:
    from ..agents.fleet import FleetError, load_fleet
    from ..agents.zenoh import zenoh_available

    if args.certs is None and args.host:
        stderr("profeta: --host goes with --certs DIR")
        return EXIT_USAGE
    try:
        fleet = load_fleet(args.fleet_file, require_tls_files=args.certs is None)
    except FleetError as exc:
        stderr(render(exc.diagnostic()) if exc.span is not None else f"profeta: {args.fleet_file}: {exc.message}")
        return EXIT_LOAD
    if args.certs is not None:
        return _make_certificates(args, fleet)
    if not zenoh_available():
        stderr('profeta: the router needs the zenoh extra: pip install "profeta_lang[zenoh]"')
        return EXIT_USAGE
    return _serve(fleet)


def _make_certificates(args: argparse.Namespace, fleet: Any) -> int:
    try:
        from ..agents.certs import make_certificates
    except ImportError:
        stderr('profeta: --certs needs the cryptography package: pip install "profeta_lang[zenoh]"')
        return EXIT_USAGE
    logins = [agent.user for agent in fleet.agents]
    clash = next((name for name in logins if name in ("ca", "router")), None)
    if clash is not None:
        stderr(f"profeta: an agent named {clash!r} would overwrite {clash}.pem: rename it for --certs")
        return EXIT_USAGE
    try:
        written = make_certificates(args.certs, logins, args.host, fleet.name)
    except (OSError, ValueError) as exc:
        stderr(f"profeta: --certs {args.certs}: {getattr(exc, 'strerror', None) or exc}")
        return EXIT_USAGE
    print(f"profeta: wrote {len(written)} files to {args.certs} (ca.pem, router.pem/.key, one .pem/.key per agent)")
    return EXIT_OK


def _serve(fleet: Any) -> int:
    from ..agents.router import Router

    received: list[int] = []  # a list, no lock: the handler must never wait for one (it runs on this thread)

    def handle(signum: int, _frame: object) -> None:
        received.append(signum)

    saved = {sig: signal.signal(sig, handle) for sig in (signal.SIGINT, signal.SIGTERM)}
    router = Router(fleet)
    try:
        try:
            router.open()
        except Exception as exc:  # a port in use, an unreadable certificate: one line
            stderr(f"profeta: the router for fleet {fleet.name} could not start: {_first_line(exc)}")
            return EXIT_USAGE
        print(f"profeta: router for fleet {fleet.name} on {', '.join(fleet.listen)} ({len(fleet.agents)} agents)",
              flush=True)
        while not received:  # the sleep ends early on a signal
            time.sleep(0.5)
    finally:
        router.close()
        for sig, old in saved.items():
            signal.signal(sig, old)
    stderr("profeta: terminated" if received[0] == signal.SIGTERM else "profeta: interrupted")
    return EXIT_TERMINATED if received[0] == signal.SIGTERM else EXIT_INTERRUPTED


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return (text[0] if text else type(exc).__name__).split("  at /")[0]
