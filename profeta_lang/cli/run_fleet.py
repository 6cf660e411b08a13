"""``profeta run``'s options to join a fleet through its router (``--router``, the login, TLS), and the Zenoh transport made from them.

Without ``--router`` an agent is a Zenoh peer (``--listen``/``--connect``), as
before: peer mode trusts its network. With it the agent is a client of the
router of ``profeta router fleet.toml``, logged in as ``--user`` (default: the
agent's name) with the password of ``--password-file`` or of the environment
variable ``--password-env`` names (default ``PROFETA_PASSWORD``): never on the
command line, where ``ps`` shows it. ``--tls-ca``, ``--tls-cert`` and
``--tls-key`` are for ``tls/`` endpoints (the last two: mutual TLS).
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any

from ..core.faults import describe
from .commands import EXIT_USAGE
from .output import stderr

__all__ = ["VIRTUAL_REFUSAL", "add_fleet_options", "misplaced_fleet_option", "open_failed", "over_zenoh", "zenoh_limits",
           "zenoh_transport"]

#: Virtual time over the network without one clock for the fleet (R34).
VIRTUAL_REFUSAL = ("profeta: virtual time over the network needs one clock for the whole fleet: give every agent "
                   "--lockstep a,b,c,d (the fleet's agents, in the order they run), or run with --real-time")

#: The environment variable a password is read from by default.
PASSWORD_ENV = "PROFETA_PASSWORD"


def add_fleet_options(p: argparse.ArgumentParser) -> None:
    """Add ``--router``, ``--user``, ``--password-file``, ``--password-env`` and ``--tls-*`` to ``profeta run``."""
    p.add_argument("--router", default=None, metavar="ENDPOINT",
                   help="join the fleet through its router (profeta router fleet.toml) at ENDPOINT "
                        "(tcp/host:7447, tls/host:7447) as a Zenoh client; needs the zenoh extra")
    p.add_argument("--user", default=None, metavar="NAME",
                   help="with --router: the login (default: the agent's name)")
    p.add_argument("--password-file", default=None, metavar="FILE",
                   help="with --router: read the password from FILE (its first line)")
    p.add_argument("--password-env", default=PASSWORD_ENV, metavar="VAR",
                   help=f"with --router: read the password from the environment variable VAR (default: {PASSWORD_ENV})")
    p.add_argument("--tls-ca", default=None, metavar="FILE", help="with a tls/ router: the fleet's CA certificate (PEM)")
    p.add_argument("--tls-cert", default=None, metavar="FILE",
                   help="with a tls/ router: this agent's certificate, its common name the agent's name (mutual TLS)")
    p.add_argument("--tls-key", default=None, metavar="FILE", help="with --tls-cert: its private key (PEM)")
    p.add_argument("--message-limit", type=_byte_count, default=None, metavar="BYTES",
                   help="over Zenoh: drop, with a warning, a message larger than BYTES (1000000, 500kB, 2MB; "
                        "default 1MB; 0: no limit)")
    p.add_argument("--message-rate", type=_rate, default=None, metavar="N",
                   help="over Zenoh: take from one sender at most N messages a second on average, in bursts of up "
                        "to 2.5 s of that; more are dropped with a warning (default 2000; 0: no limit)")


def _byte_count(text: str) -> int:
    """``1000000``, ``500kB``, ``2MB`` as bytes (for argparse: a bad one is its usage error)."""
    units = {"kb": 1_000, "k": 1_000, "mb": 1_000_000, "m": 1_000_000, "b": 1}
    low = text.strip().lower()
    for unit in ("kb", "mb", "k", "m", "b"):
        if low.endswith(unit):
            number, scale = low[: -len(unit)].strip(), units[unit]
            break
    else:
        number, scale = low, 1
    try:
        value = int(float(number) * scale)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of bytes (1000000, 500kB, 2MB)") from None
    if value < 0:
        raise argparse.ArgumentTypeError("a message size limit cannot be negative")
    return value


def _rate(text: str) -> float:
    """Messages a second, 0 or more (for argparse)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of messages a second") from None
    if not value >= 0 or value == float("inf"):
        raise argparse.ArgumentTypeError("a message rate is 0 (no limit) or more messages a second")
    return value


def zenoh_limits(args: argparse.Namespace) -> dict:
    """``--message-limit`` and ``--message-rate`` as a Zenoh transport's keyword arguments (0: no limit)."""
    from ..agents.guard import MAX_BYTES, RATE, burst_for

    limit = getattr(args, "message_limit", None)
    rate = getattr(args, "message_rate", None)
    limit = MAX_BYTES if limit is None else (limit or None)
    rate = RATE if rate is None else (rate or None)
    return {"max_bytes": limit, "rate": rate, "burst": burst_for(rate)}


def misplaced_fleet_option(args: argparse.Namespace) -> bool:
    """True (and said) when a login or TLS option is given without ``--router``."""
    if getattr(args, "router", None) is not None:
        return False
    given = [flag for flag, value in (("--user", args.user), ("--password-file", args.password_file),
                                      ("--tls-ca", args.tls_ca), ("--tls-cert", args.tls_cert),
                                      ("--tls-key", args.tls_key)) if value]
    if given:
        stderr(f"profeta: {given[0]} goes with --router ENDPOINT")
    return bool(given)


def over_zenoh(args: argparse.Namespace) -> bool:
    """True when the run talks to other processes over Zenoh (as a peer or through a router)."""
    return bool(args.listen or args.connect or getattr(args, "router", None))


def _client(args: argparse.Namespace, names: list[str]) -> dict[str, Any] | None:
    """The router's client settings for ``args``, {} without ``--router``; None (said) on a mistake."""
    from ..agents.fleet import client_settings

    router = getattr(args, "router", None)
    if router is None:
        return {}
    tls = {"--tls-ca": args.tls_ca, "--tls-cert": args.tls_cert, "--tls-key": args.tls_key}
    if args.listen or args.connect:
        stderr("profeta: --router joins through the fleet's router: no --listen/--connect with it")
        return None
    if "/" not in router:
        stderr(f"profeta: --router {router}: an endpoint is tcp/HOST:PORT or tls/HOST:PORT")
        return None
    if bool(args.tls_cert) != bool(args.tls_key):
        stderr("profeta: --tls-cert and --tls-key go together (the agent's certificate and its key)")
        return None
    for flag, value in tls.items():
        if value and not Path(value).is_file():
            stderr(f"profeta: {flag} {value}: no such file")
            return None
    if router.startswith("tls/") and not args.tls_ca:
        stderr("profeta: a tls/ router needs --tls-ca FILE (the fleet's CA certificate)")
        return None
    password = None
    if args.password_file:
        try:
            password = Path(args.password_file).read_text(encoding="utf-8").splitlines()[0]
        except (OSError, UnicodeDecodeError, IndexError) as exc:
            stderr(f"profeta: --password-file {args.password_file}: cannot read a password from it"
                   + (f" ({exc.strerror})" if isinstance(exc, OSError) and exc.strerror else ""))
            return None
    elif os.environ.get(args.password_env):
        password = os.environ[args.password_env]
    user = args.user
    if user is None and password is not None:
        if len(names) != 1:
            stderr(f"profeta: {len(names)} agents share this process's login: name it with --user NAME")
            return None
        user = names[0]
    if password is None and not args.tls_cert:
        stderr(f"profeta: --router needs a login: --password-file FILE or ${args.password_env} "
               "(or, with mutual TLS, --tls-cert and --tls-key)")
        return None
    return client_settings(router, user, password, args.tls_ca, args.tls_cert, args.tls_key)


def zenoh_transport(args: argparse.Namespace, names: list[str], nodes: bool = False,
                    lockstep: list[str] | None = None, bus: bool = False, wake: Any = None) -> Any:
    """A Zenoh transport for the agents ``names`` (a ZenohNodes for several Jason agents, a Lockstep for an agent
    of a fleet in lock-step, R34, a ZenohBus for a system of several .pfa agents, calling ``wake`` when
    something comes); None when refused (said).

    The session opens when the first agent attaches: :func:`open_failed` says why it could not.
    """
    from ..agents.fleet import valid_agent_name
    from ..agents.zenoh import ZenohNodes, ZenohTransport, zenoh_available

    if not zenoh_available():
        stderr('profeta: --listen/--connect/--router need the zenoh extra: pip install "profeta_lang[zenoh]"')
        return None
    bad = next((name for name in names if not valid_agent_name(name)), None)
    if bad is not None:
        stderr(f"profeta: {bad!r} cannot be an agent's name over Zenoh: letters, digits, _ . - (one part of a key); "
               "name it with --name")
        return None
    client = _client(args, names)
    if client is None:
        return None
    warn = (lambda text: None) if getattr(args, "quiet", False) else _warn
    if lockstep:
        from ..agents.lockstep import Lockstep

        return Lockstep(lockstep, args.listen, args.connect, args.fleet, client=client, warn=warn, **zenoh_limits(args))
    if bus:
        from ..agents.zenoh_bus import ZenohBus

        return ZenohBus(args.listen, args.connect, args.fleet, client=client, warn=warn, wake=wake,
                        **zenoh_limits(args))
    return (ZenohNodes if nodes else ZenohTransport)(args.listen, args.connect, args.fleet, client=client, warn=warn,
                                                     **zenoh_limits(args))


def _warn(text: str) -> None:
    stderr(f"profeta: warning: {text}")


def open_failed(args: argparse.Namespace, exc: BaseException) -> int:
    """Say in one line why the Zenoh session did not open; the exit code (a usage error)."""
    router = getattr(args, "router", None)
    if router is not None and "Unable to connect" in str(exc):
        stderr(f"profeta: the router at {router} refused this agent: wrong user or password, or a certificate it "
               "does not accept (or no router listens there)")
    else:
        stderr(f"profeta: cannot open the Zenoh session: {describe(exc)}")
    return EXIT_USAGE
