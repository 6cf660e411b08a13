"""Starting beside a robot: what the first cycles send waits for its peer instead of being lost.

A program's node opens when the engine starts, and DDS discovery takes a
moment (tens of milliseconds on one machine): a message published in the
first cycle, before any subscriber matched, reaches nobody, and a request
or goal sent before the server was discovered is dropped. So:

* a publisher holds its messages until a subscriber matched, up to its
  ``wait_match`` seconds (2 by default; 0 turns it off), then publishes
  them in order; it waits only once, at start-up, and afterwards publishes
  at once, with or without subscribers;
* a service call or a goal whose server is not discovered yet is sent when
  it is, within the call's ``timeout`` (the one that already bounds the
  answer): no server by then fails it with ``action_failed`` (R19).

Neither blocks the engine: the waiting is done by a short-lived thread.
"""

from __future__ import annotations

import threading
import time
from typing import Any, Callable

from ..core.errors import Severity
from .closing import note_sent

__all__ = ["publish", "when_ready", "wait_for_subscriber", "wait_matched", "POLL", "WAIT_MATCH"]

#: How often a waiting publisher or call looks at the graph again, seconds.
POLL = 0.01
#: A publisher's start-up wait for its first subscriber, seconds, when its declaration names none.
WAIT_MATCH = 2.0


def wait_for_subscriber(binding: Any, seconds: Any) -> None:
    """Give a PublishBinding its start-up wait (``wait_match``: None is the default, 0 none); checked."""
    if seconds is None:
        seconds = WAIT_MATCH
    if not isinstance(seconds, (int, float)) or isinstance(seconds, bool) or seconds < 0:
        raise ValueError(f"wait_match is a number of seconds, 0 or more, not {seconds!r}")
    binding.wait_match = float(seconds)
    binding.startup_lock = threading.Lock()
    binding.startup_done = binding.wait_match == 0
    binding.held = None


def publish(binding: Any, publisher: Any, msg: Any) -> None:
    """Publish ``msg`` for ``binding`` (a PublishBinding), held while its start-up wait lasts."""
    if binding.startup_done:
        publisher.publish(msg)
        note_sent(binding)
        return
    with binding.startup_lock:
        if binding.startup_done:
            pass
        elif binding.held is not None:  # the wait runs: in order behind the others
            binding.held.append(msg)
            return
        elif binding.wait_match > 0 and publisher.get_subscription_count() == 0:
            binding.held = [msg]
            threading.Thread(target=_release, args=(binding, publisher), daemon=True,
                             name=f"ros2-wait-{binding.name}").start()
            return
        else:
            binding.startup_done = True
    publisher.publish(msg)
    note_sent(binding)


def _release(binding: Any, publisher: Any) -> None:
    """Wait for a subscriber (or the end of ``wait_match``), then publish what was held, in order."""
    end = time.monotonic() + binding.wait_match
    matched = False
    while time.monotonic() < end and binding.publisher is publisher:
        try:
            if publisher.get_subscription_count() > 0:
                matched = True
                break
        except Exception:  # noqa: BLE001 - the node closed under the wait
            return
        time.sleep(POLL)
    with binding.startup_lock:
        held, binding.held = binding.held or [], None
        binding.startup_done = True
        if binding.publisher is not publisher:
            return  # closed meanwhile: nothing to publish on
        for msg in held:
            publisher.publish(msg)
        if held:
            note_sent(binding)
    if not matched:
        binding.report(Severity.WARNING, f"topic {binding.topic}: no subscriber matched within {binding.wait_match:g} s "
                       f"of start-up; {len(held)} held message(s) were published to nobody",
                       "start the robot first, or raise `wait_match` on this line")


def when_ready(is_ready: Callable[[], bool], send: Callable[[], None], timeout: float,
               settled: Callable[[], bool] = lambda: False, sent: list | None = None) -> None:
    """``send()`` now if ``is_ready()``, else as soon as it is, within ``timeout`` seconds (then never).

    ``settled()`` True means the call ended meanwhile (its timeout fired): a
    goal sent then would run on the robot for a program that gave it up.
    ``sent`` gets True appended when it is sent (the timeout's message
    says whether a server was seen, without asking a node that may be gone).
    """
    if sent is not None:
        inner, send = send, lambda: (sent.append(True), inner())
    if is_ready():
        send()
        return

    def wait() -> None:
        end = time.monotonic() + timeout
        while time.monotonic() < end and not settled():
            try:
                if is_ready():
                    if not settled():
                        send()
                    return
            except Exception:  # noqa: BLE001 - the node closed under the wait: the timeout reports it
                return
            time.sleep(POLL)

    threading.Thread(target=wait, daemon=True, name="ros2-wait-server").start()


def wait_matched(bridge: Any, bindings: list, seconds: float) -> bool:
    """Wait until each of ``bindings`` has a peer (``RosBridge.wait_matched``); False when ``seconds`` pass first."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        node = bridge.runtime.node if bridge.runtime is not None else None
        if node is not None and all(b.matched(node) for b in bindings):
            return True
        time.sleep(0.02)
    return False
