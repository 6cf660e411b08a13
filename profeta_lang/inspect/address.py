"""Where the inspector may be served and who may ask it: what counts as this machine's own address."""

from __future__ import annotations

import ipaddress

__all__ = ["is_loopback"]


def is_loopback(host: str | None) -> bool:
    """True for ``localhost`` and the addresses of 127.0.0.0/8 and ``::1`` (a zone ``%lo`` allowed)."""
    if host is None:
        return False
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.split("%")[0]).is_loopback
    except ValueError:
        return False
