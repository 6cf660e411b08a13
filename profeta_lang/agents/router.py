"""The fleet's Zenoh router (``profeta router fleet.toml``): agents join it as clients, each under its own name.

The router authenticates every agent (user and password from the fleet file,
mutual TLS, or both) and applies the access control of
:func:`.fleet.access_control`, so an agent cannot publish as another: the
sender in a message's key (``.../from/<sender>``, :mod:`.keys`) is then the
agent that put it. The passwords go to Zenoh in a dictionary file that only
this process can read (a private temporary directory, mode 0600), removed as soon as
Zenoh has read it.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from typing import Any

from .fleet import Fleet, router_settings

__all__ = ["Router", "configure"]


def configure(zenoh: Any, settings: dict[str, Any]) -> Any:
    """A ``zenoh.Config`` with each ``path: value`` of ``settings`` inserted (values as JSON)."""
    config = zenoh.Config()
    for path, value in settings.items():
        config.insert_json5(path, json.dumps(value))
    return config


class Router:
    """The router session of ``fleet``: :meth:`open` it, :meth:`close` it (also as a ``with`` block)."""

    def __init__(self, fleet: Fleet):
        self.fleet = fleet
        self._session: Any = None
        self._private: str | None = None  # the directory holding the dictionary file

    def _dictionary(self) -> str | None:
        logins = [a for a in self.fleet.agents if a.password is not None]
        if not logins:
            return None
        for login in logins:  # Zenoh reads one "user:password" a line
            if "\n" in login.password or "\r" in login.password:
                raise ValueError(f"the password of {login.user!r} holds a line break")
        self._private = tempfile.mkdtemp(prefix="profeta-router-")  # mode 0700
        path = os.path.join(self._private, "dictionary")
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        with os.fdopen(fd, "w", encoding="utf-8") as out:
            out.writelines(f"{login.user}:{login.password}\n" for login in logins)
        return path

    def open(self) -> "Router":
        """Open the router session (it listens on the fleet's endpoints); raises what Zenoh raises."""
        import zenoh

        try:
            self._session = zenoh.open(configure(zenoh, router_settings(self.fleet, self._dictionary())))
        finally:
            self._remove()  # Zenoh has read the passwords: none stays on disk while the router runs
        return self

    def _remove(self) -> None:
        private, self._private = self._private, None
        if private is not None:
            shutil.rmtree(private, ignore_errors=True)

    def close(self) -> None:
        """Close the session (every agent loses the router) and remove the dictionary file."""
        session, self._session = self._session, None
        try:
            if session is not None:
                session.close()
        finally:
            self._remove()

    def __enter__(self) -> "Router":
        return self.open()

    def __exit__(self, *exc: Any) -> None:
        self.close()
