"""The fleet's Zenoh key expressions, made and read in one place (R23).

Under a fleet name (the first part of every key):

* ``<fleet>/agent/<shelf>/<to>/from/<sender>``: a message to the agent ``to``
  from ``sender``; ``to`` subscribes to its inbox, ``<fleet>/agent/<shelf>/<to>/from/*``;
* ``<fleet>/all/from/<sender>``: a broadcast;
* ``<fleet>/alive/<name>``: the agent's liveliness token;
* ``<fleet>/clock/from/<name>``: the lock-step clock's messages (:mod:`.lockstep`);
* ``<fleet>/flush/<name>``: the agent's flush queryable (:mod:`.zenoh`).

The sender is always the key's last part, so a router's access control can let
each login put under its own ``from/<name>`` only (:func:`.fleet.access_control`).

``<shelf>`` is two key parts, two hexadecimal digits of a CRC-32 of the
receiver's name (``b/1`` for ``r1``), the same wherever it is computed. It is there for
the router: Zenoh matches a put on a key it has not routed before against the
children of each level of its key tree one by one, so a thousand inboxes side
by side under ``<fleet>/agent`` cost it half a millisecond of CPU a message
(1,000 agents pinging at random: a new pair, a new key, nearly every time;
bench W14). On 256 shelves a level has at most 16 children, and the same
traffic costs a third of that.
"""

from __future__ import annotations

import zlib
from typing import Any

__all__ = ["broadcast_key", "inbox", "key_receiver", "key_sender", "message_key", "shelf",
           "ANY_INBOX", "FROM_ANY_INBOX"]

#: Any inbox, from anyone (what a publisher hears of, through a router's egress rules).
ANY_INBOX = "agent/*/*/*/from/*"
#: Put under any inbox: the pattern ``<fleet>/`` + this + ``<name>`` is what ``name`` may put (access control).
FROM_ANY_INBOX = "agent/*/*/*/from/"


def shelf(name: str) -> str:
    """The two key parts between ``agent`` and ``name`` in ``name``'s inbox (``"b/1"`` for ``"r1"``)."""
    h = zlib.crc32(name.encode("utf-8")) & 0xFF
    return f"{h >> 4:x}/{h & 0xF:x}"


def inbox(fleet: str, name: str) -> str:
    """The key expression ``name`` subscribes to for its messages: ``<fleet>/agent/<shelf>/<name>/from/*``."""
    return f"{fleet}/agent/{shelf(name)}/{name}/from/*"


def message_key(fleet: str, to: str | None, sender: str) -> str:
    """The key a message from ``sender`` goes under: ``to``'s inbox, or the broadcasts' when ``to`` is None."""
    if to is None:
        return broadcast_key(fleet, sender)
    return f"{fleet}/agent/{shelf(to)}/{to}/from/{sender}"


def broadcast_key(fleet: str, sender: str) -> str:
    """The key of a broadcast from ``sender``: ``<fleet>/all/from/<sender>``."""
    return f"{fleet}/all/from/{sender}"


def key_sender(key: Any) -> str:
    """The last part of a message's key: its sender, as the key says (check it with ``valid_agent_name``)."""
    return str(key).rsplit("/", 1)[-1]


def key_receiver(key: Any) -> str | None:
    """The receiver of a message's key (``<to>`` of ``.../agent/<shelf>/<to>/from/<sender>``); None for a broadcast's
    key, and for any key that is no inbox's."""
    parts = str(key).split("/")
    if len(parts) >= 7 and parts[-6] == "agent" and parts[-2] == "from":
        to = parts[-3]
        if f"{parts[-5]}/{parts[-4]}" == shelf(to):
            return to
    return None
