"""The fleet's Zenoh keys (agents/keys.py): inboxes on shelves, the sender and receiver read back.

These need no Zenoh: the keys are strings, and every process of a fleet must make
the same ones (a shelf computed differently on two machines is a lost message).
"""

from __future__ import annotations

from collections import Counter

from profeta_lang.agents.keys import (
    ANY_INBOX,
    broadcast_key,
    inbox,
    key_receiver,
    key_sender,
    message_key,
    shelf,
)


def test_a_shelf_is_two_hex_key_parts_fixed_by_the_name():
    # Fixed values: a CRC-32 is the same on every machine and Python (hash() is not).
    assert shelf("r1") == "b/1"
    assert shelf("dispatcher") == "a/c"
    assert all(len(p) == 1 and p in "0123456789abcdef" for p in shelf("forklift_7").split("/"))


def test_a_thousand_agents_spread_over_the_shelves():
    # The point of shelves: no level of the router's key tree holds more than a few dozen children.
    shelves = Counter(shelf(f"a{i}") for i in range(1000))
    firsts = Counter(s.split("/")[0] for s in shelves.elements())
    assert len(firsts) == 16
    assert len(shelves) > 200 and max(shelves.values()) < 15


def test_a_message_goes_under_its_receivers_inbox_and_names_its_sender_last():
    key = message_key("f", "r1", "dispatcher")
    assert key == "f/agent/b/1/r1/from/dispatcher"
    assert inbox("f", "r1") == "f/agent/b/1/r1/from/*"
    assert key_sender(key) == "dispatcher" and key_receiver(key) == "r1"
    assert message_key("f", None, "dispatcher") == broadcast_key("f", "dispatcher") == "f/all/from/dispatcher"
    assert key_receiver("f/all/from/dispatcher") is None and key_sender("f/all/from/dispatcher") == "dispatcher"


def test_a_key_on_the_wrong_shelf_or_of_the_old_layout_names_no_receiver():
    assert key_receiver("f/agent/0/0/r1/from/a") is None  # r1's shelf is b/1
    assert key_receiver("f/agent/r1/from/a") is None  # the layout before shelves
    assert key_receiver("f/clock/from/a") is None


def test_the_access_patterns_cover_every_inbox():
    # ANY_INBOX, after the fleet's name, has as many parts as an inbox's key, each a single-part wildcard or equal.
    key = message_key("f", "someone", "else").split("/")[1:]
    pattern = ANY_INBOX.split("/")
    assert len(key) == len(pattern)
    assert all(p in ("*", k) for p, k in zip(pattern, key))
