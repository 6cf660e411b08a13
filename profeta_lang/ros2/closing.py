"""Closing a program's node without losing what it said last: its last messages, its goals' cancels.

A stop plan's ``drive(0, 0)`` (R37) is published just before the node
closes. Publishing returns once the message is handed to DDS, not once the
robot has it: on one machine Fast DDS hands it over through shared memory,
which the subscriber maps when it reads, and a writer destroyed before then
takes the message with it (seen once in some twenty runs of a loaded host:
the robot's last command stayed 0.3 m/s). Waiting for the readers' acknowledgement
does not help: a reader in another process acknowledges at the writer's next
heartbeat, seconds later. So the node lingers: it closes no sooner than
:data:`LINGER` seconds after the last message any of its publishers sent
(measured: the zero reaches the robot about 1 ms after it is published).
A program that published nothing lately closes at once.
"""

from __future__ import annotations

import time
from typing import Any

__all__ = ["LINGER", "linger", "note_sent", "wait_for_cancels"]

#: How long after its last published message a node may close, seconds.
LINGER = 0.25


def note_sent(binding: Any) -> None:
    """A message was just published for ``binding`` (a PublishBinding): its node lingers after it."""
    binding.bridge.last_sent = time.monotonic()


def linger(bridge: Any, seconds: float = LINGER) -> None:
    """Wait until ``seconds`` have passed since ``bridge``'s last published message (at once when they have)."""
    left = bridge.last_sent
    if left is None:
        return
    left += seconds - time.monotonic()
    if left > 0:
        time.sleep(left)


def wait_for_cancels(records: list, seconds: float) -> None:
    """Wait at most ``seconds`` in all for the servers to answer the cancels of ``records`` (goals)."""
    end = time.monotonic() + seconds
    for record in records:
        future = record.cancel_future
        while future is not None and not future.done() and time.monotonic() < end:
            time.sleep(0.01)
