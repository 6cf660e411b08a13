"""A fleet file (TOML): the router's endpoints, the agents, their credentials; and the access rules made from it.

``profeta router fleet.toml`` (:mod:`.router`) reads one; this module only
reads and checks it, and builds the Zenoh access control that lets each agent
publish under its own name only (docs/messages.md, "Running a fleet on
several machines"). The file::

    fleet = "warehouse"                  # the first part of every key
    listen = ["tcp/0.0.0.0:7447"]        # the router's endpoints

    [tls]                                # optional: TLS on tls/ endpoints
    ca = "certs/ca.pem"
    certificate = "certs/router.pem"
    key = "certs/router.key"
    mutual = true                        # each agent shows a certificate whose common name is its name

    [agents.dispatcher]
    password_env = "WAREHOUSE_DISPATCHER_PASSWORD"
    [agents.r1]
    password_file = "secrets/r1.password"
    [agents.shop]                        # one process carrying several agents
    password = "change me"
    names = ["till", "clerk"]

An agent's login name is its table's name; ``names`` (default: that one name)
are the agent names it may speak as. Paths are relative to the file.
"""

from __future__ import annotations

import os
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..core.errors import ProfetaError
from ..core.ir import Span
from .keys import ANY_INBOX, FROM_ANY_INBOX
from .keys import inbox as inbox_of

__all__ = [
    "KEY_PART",
    "Fleet",
    "FleetAgent",
    "FleetError",
    "FleetTls",
    "access_control",
    "client_settings",
    "load_fleet",
    "router_settings",
    "valid_agent_name",
]

#: An agent's name as one chunk of a Zenoh key: no wildcard (``*``), no ``$``, ``#``, ``?``, no ``/``.
KEY_PART = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.\-]*\Z")


def valid_agent_name(name: Any) -> bool:
    """True when ``name`` can be one chunk of a key (and so an agent's name on Zenoh)."""
    return isinstance(name, str) and KEY_PART.match(name) is not None


class FleetError(ProfetaError):
    """A mistake in a fleet file, with where it is (``fleet.toml:4:1``)."""


@dataclass(frozen=True)
class FleetTls:
    """The router's TLS files (absolute paths) and whether each agent must show its own certificate."""

    ca: str
    certificate: str
    key: str
    mutual: bool = True


@dataclass(frozen=True)
class FleetAgent:
    """One login: its user name, the agent names it speaks as, its password (None under mutual TLS alone)."""

    user: str
    names: tuple[str, ...]
    password: str | None = field(default=None, repr=False)


@dataclass(frozen=True)
class Fleet:
    """A fleet file, read and checked."""

    name: str
    listen: tuple[str, ...]
    agents: tuple[FleetAgent, ...]
    tls: FleetTls | None = None
    path: str = "<fleet>"


class _Where:
    """Finds the line of a key or table in the file's text, for messages that point at it."""

    def __init__(self, path: str, text: str):
        self.path = path
        self.lines = text.splitlines()

    def span(self, *needles: str) -> Span:
        for needle in needles:
            pattern = re.compile(rf"^\s*(\[\s*{re.escape(needle)}\s*\]|{re.escape(needle)}\s*=)")
            for n, line in enumerate(self.lines, 1):
                found = pattern.search(line)
                if found:
                    return Span(self.path, n, found.start(1) + 1)
        return Span(self.path, 1, 1)

    def error(self, message: str, *needles: str) -> FleetError:
        return FleetError(message, self.span(*needles))


def load_fleet(path: str | os.PathLike, environ: dict[str, str] | None = None, require_tls_files: bool = True) -> Fleet:
    """Read and check the fleet file at ``path``; :class:`FleetError` (with its line) on a mistake.

    ``require_tls_files=False`` accepts ``[tls]`` files that are not there yet
    (``profeta router --certs`` is about to write them).
    """
    path = str(path)
    environ = os.environ if environ is None else environ
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise FleetError(f"cannot read the fleet file: {exc.strerror or exc}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        found = re.search(r"\(at line (\d+), column (\d+)\)", str(exc))
        span = Span(path, int(found.group(1)), int(found.group(2))) if found else Span(path, 1, 1)
        message = re.sub(r"\s*\(at (line \d+, column \d+|end of document)\)", "", str(exc))
        raise FleetError(f"not TOML: {message}", span) from None
    where = _Where(path, text)
    base = Path(path).resolve().parent
    known = {"fleet", "listen", "tls", "agents"}
    for key in data:
        if key not in known:
            raise where.error(f"unknown key {key!r} (a fleet file has {', '.join(sorted(known))})", key)
    name = data.get("fleet", "profeta")
    if not valid_agent_name(name):
        raise where.error("fleet must be a name of letters, digits, _ . - (one part of a key)", "fleet")
    listen = data.get("listen")
    if not isinstance(listen, list) or not listen or not all(isinstance(e, str) and "/" in e for e in listen):
        raise where.error('listen must be a list of endpoints, e.g. listen = ["tcp/0.0.0.0:7447"]', "listen")
    tls = _tls(data.get("tls"), where, base, require_tls_files)
    if tls is None and any(e.startswith(("tls/", "quic/")) for e in listen):
        raise where.error("a tls/ endpoint needs a [tls] table (ca, certificate, key)", "listen")
    agents = data.get("agents")
    if not isinstance(agents, dict) or not agents:
        raise where.error("a fleet needs its agents: one [agents.NAME] table each", "agents", "fleet")
    logins = tuple(_agent(user, spec, where, base, environ, tls) for user, spec in agents.items())
    spoken: dict[str, str] = {}
    for login in logins:
        for agent in login.names:
            if agent in spoken:
                raise where.error(f"the agent {agent!r} is spoken for by both {spoken[agent]!r} and {login.user!r}",
                                  f"agents.{login.user}")
            spoken[agent] = login.user
    with_password = [a.user for a in logins if a.password is not None]
    if with_password and len(with_password) != len(logins):
        missing = next(a.user for a in logins if a.password is None)
        raise where.error(f"agent {missing!r} has no password while others have one: the router asks every "
                          "agent for one, or (with mutual TLS) none", f"agents.{missing}")
    return Fleet(name, tuple(listen), logins, tls, path)


def _tls(spec: Any, where: _Where, base: Path, require_files: bool) -> FleetTls | None:
    if spec is None:
        return None
    if not isinstance(spec, dict):
        raise where.error("tls must be a table: [tls] with ca, certificate and key", "tls")
    files = {}
    for key in ("ca", "certificate", "key"):
        value = spec.get(key)
        if not isinstance(value, str):
            raise where.error(f"[tls] needs {key} = \"FILE\" (PEM)", "tls")
        file = base / value
        if require_files and not file.is_file():
            raise where.error(f"[tls] {key}: no file {value}", key, "tls")
        files[key] = str(file)
    mutual = spec.get("mutual", True)
    if not isinstance(mutual, bool):
        raise where.error("[tls] mutual must be true or false", "mutual", "tls")
    unknown = set(spec) - {"ca", "certificate", "key", "mutual"}
    if unknown:
        raise where.error(f"[tls] has no key {sorted(unknown)[0]!r}", sorted(unknown)[0], "tls")
    return FleetTls(files["ca"], files["certificate"], files["key"], mutual)


def _agent(user: str, spec: Any, where: _Where, base: Path, environ: Any, tls: FleetTls | None) -> FleetAgent:
    table = f"agents.{user}"
    if not valid_agent_name(user):
        raise where.error(f"{user!r} is not an agent name (letters, digits, _ . -)", table, "agents")
    if not isinstance(spec, dict):
        raise where.error(f"agents.{user} must be a table: [agents.{user}]", table, "agents")
    unknown = set(spec) - {"password", "password_file", "password_env", "names"}
    if unknown:
        raise where.error(f"[{table}] has no key {min(unknown)!r} (password, password_file, password_env, "
                          "names)", min(unknown), table)
    names = spec.get("names", [user])
    if not isinstance(names, list) or not names or not all(valid_agent_name(n) for n in names):
        raise where.error(f"[{table}] names must be a list of agent names", table)
    given = [key for key in ("password", "password_file", "password_env") if key in spec]
    if len(given) > 1:
        raise where.error(f"[{table}] gives both {given[0]} and {given[1]}: give one", table)
    password = None
    if given == ["password"]:
        password = spec["password"]
    elif given == ["password_file"]:
        file = base / str(spec["password_file"])
        try:
            password = file.read_text(encoding="utf-8").strip("\r\n")
        except (OSError, UnicodeDecodeError) as exc:
            raise where.error(f"[{table}] password_file: cannot read {spec['password_file']}: "
                              f"{getattr(exc, 'strerror', None) or exc}", table) from None
    elif given == ["password_env"]:
        password = environ.get(str(spec["password_env"]))
        if password is None:
            raise where.error(f"[{table}] password_env: the environment has no {spec['password_env']}", table)
    if password is not None and (not isinstance(password, str) or not password):
        raise where.error(f"[{table}] the password must be a non-empty string", table)
    if password is None and not (tls is not None and tls.mutual):
        raise where.error(f"[{table}] needs password, password_file or password_env (or mutual TLS in [tls])",
                          table)
    return FleetAgent(user, tuple(names), password)


def _rule(rid: str, flow: str, messages: list[str], keys: list[str]) -> dict:
    return {"id": rid, "permission": "allow", "flows": [flow], "messages": messages, "key_exprs": keys}


def access_control(fleet: Fleet) -> dict:
    """Zenoh's ``access_control`` section for ``fleet``: deny by default; each login speaks as its names only.

    A login may put under ``<fleet>/agent/*/*/*/from/<name>`` (any inbox, :mod:`.keys`), ``<fleet>/all/from/<name>`` and
    ``<fleet>/clock/from/<name>``, hold its liveliness token at ``<fleet>/alive/<name>``, and
    subscribe to its own inboxes, the broadcasts, the clock and the liveliness of
    ``<fleet>/alive/*`` (with the query that gives a late joiner who is there already), and
    answer a stopping peer's flush at ``<fleet>/flush/<name>`` (and ask ``<fleet>/flush/*`` itself).
    The router hands it only what it may subscribe to, and tells it of the fleet's
    subscribers (the egress rules; Zenoh's publishers need them).
    """
    f = fleet.name
    rules: list[dict] = []
    subjects: list[dict] = []
    policies: list[dict] = []
    for n, login in enumerate(fleet.agents):
        names = login.names
        ingress = _rule(f"in{n}", "ingress", ["put"],
                        [k for a in names for k in (f"{f}/{FROM_ANY_INBOX}{a}", f"{f}/all/from/{a}", f"{f}/clock/from/{a}")])
        tokens = _rule(f"token{n}", "ingress", ["liveliness_token"], [f"{f}/alive/{a}" for a in names])
        inbox = [inbox_of(f, a) for a in names]
        listens = _rule(f"sub{n}", "ingress", ["declare_subscriber"], inbox + [f"{f}/all/from/*", f"{f}/clock/**"])
        alive = _rule(f"alive{n}", "ingress", ["declare_liveliness_subscriber", "liveliness_query"], [f"{f}/alive/*"])
        out = _rule(f"out{n}", "egress", ["put"], inbox + [f"{f}/all/from/*", f"{f}/clock/**"])
        seen = _rule(f"seen{n}", "egress", ["liveliness_token", "reply"], [f"{f}/alive/*"])
        # A publisher hears of the subscribers it matches (Zenoh filters at the writer): denied those
        # declarations, a declared publisher's first put got through and every later one was dropped.
        hears = _rule(f"hears{n}", "egress", ["declare_subscriber"],
                      [f"{f}/{ANY_INBOX}", f"{f}/all/from/*", f"{f}/clock/**"])
        # The flush of a stopping agent (agents/zenoh.py): it asks <fleet>/flush/*, each peer's queryable
        # answers under its own name only.
        flushes = [f"{f}/flush/{a}" for a in names]
        confirms = _rule(f"confirm{n}", "ingress", ["declare_queryable", "reply"], flushes)
        asks = _rule(f"flush{n}", "ingress", ["query"], [f"{f}/flush/*"])
        flushed = _rule(f"flushed{n}", "egress", ["query", "reply", "declare_queryable"], [f"{f}/flush/*"])
        group = [ingress, tokens, listens, alive, out, seen, hears, confirms, asks, flushed]
        rules += group
        subject: dict[str, Any] = {"id": f"login{n}"}
        if login.password is not None:
            subject["usernames"] = [login.user]
        if fleet.tls is not None and fleet.tls.mutual:
            subject["cert_common_names"] = [login.user]
        subjects.append(subject)
        policies.append({"id": f"policy{n}", "rules": [r["id"] for r in group], "subjects": [subject["id"]]})
    return {"enabled": True, "default_permission": "deny", "rules": rules, "subjects": subjects, "policies": policies}


def client_settings(router: str, user: str | None = None, password: str | None = None, tls_ca: str | None = None,
                    tls_cert: str | None = None, tls_key: str | None = None) -> dict[str, Any]:
    """Zenoh configuration for an agent that joins a fleet through the router at ``router`` (client mode).

    The keys are Zenoh's configuration paths, the values what goes there (as JSON).
    ``user``/``password`` log in (the router's dictionary); ``tls_ca`` checks the
    router's certificate, ``tls_cert``/``tls_key`` are the agent's own (mutual TLS).
    """
    settings: dict[str, Any] = {"mode": "client", "connect/endpoints": [router], "listen/endpoints": []}
    if password is not None:
        settings["transport/auth/usrpwd/user"] = user or ""
        settings["transport/auth/usrpwd/password"] = password
    if tls_ca:
        settings["transport/link/tls/root_ca_certificate"] = tls_ca
    if tls_cert and tls_key:
        settings["transport/link/tls/connect_certificate"] = tls_cert
        settings["transport/link/tls/connect_private_key"] = tls_key
        settings["transport/link/tls/enable_mtls"] = True
    return settings


def router_settings(fleet: Fleet, dictionary_file: str | None) -> dict[str, Any]:
    """Zenoh configuration of the fleet's router: router mode, no scouting, authentication, access control."""
    settings: dict[str, Any] = {
        "mode": "router", "listen/endpoints": list(fleet.listen), "connect/endpoints": [],
        "scouting/multicast/enabled": False, "scouting/gossip/enabled": False,
        "access_control": access_control(fleet),
    }
    if dictionary_file is not None:
        settings["transport/auth/usrpwd/dictionary_file"] = dictionary_file
    if fleet.tls is not None:
        settings["transport/link/tls/root_ca_certificate"] = fleet.tls.ca
        settings["transport/link/tls/listen_certificate"] = fleet.tls.certificate
        settings["transport/link/tls/listen_private_key"] = fleet.tls.key
        settings["transport/link/tls/enable_mtls"] = fleet.tls.mutual
    return settings
