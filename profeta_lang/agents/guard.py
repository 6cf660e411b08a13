"""What a node of a fleet lets through from the network: bad traffic dropped with a warning, never a fault (R23).

A Zenoh callback hands each payload to :meth:`Admission.take` before it is
decoded. A payload larger than the limit (1 MB by default) is dropped
unread; so is one from a sender that sends faster than its allowance (a
token bucket a sender: ``rate`` messages a second on average, bursts of up to
``burst``), so that a flood can neither fill the agent's memory nor starve
its cycle; a payload that is not a message (not JSON, the wrong shape) is
dropped by the transport, which says so through :meth:`Admission.refuse`.

Each drop is a warning naming the sender, but not one line a message: the
first drop of a kind from a sender is said at once, later ones are counted
and summed up in one line at most every :data:`WARN_EVERY` seconds, and
what is still unsaid when the node closes (:meth:`Admission.close`).
Bookkeeping is bounded too: at most :data:`MAX_SENDERS` senders are tracked
(the longest quiet one is forgotten first), so made-up sender names cannot
grow it.
"""

from __future__ import annotations

import threading
import time
from typing import Callable

__all__ = ["Admission", "MAX_BYTES", "RATE", "BURST", "WARN_EVERY", "MAX_SENDERS", "burst_for"]

#: The largest payload taken, in bytes (``--message-limit``).
MAX_BYTES = 1_000_000
#: A sender's allowance: messages a second on average (``--message-rate``) ...
RATE = 2_000.0
#: ... and the most it may send at once, on top of that average (2.5 s of it: :func:`burst_for`).
BURST = 5_000
#: Seconds between two warnings about the same sender and kind of drop.
WARN_EVERY = 5.0
#: Senders tracked at once (allowances and warnings).
MAX_SENDERS = 10_000

def burst_for(rate: float | None) -> int:
    """The burst that goes with an average ``rate``: what a sender may send in 2.5 s at once (at least 1)."""
    return BURST if rate is None else max(1, int(rate * 2.5))


_WHY = {
    "large": "larger than {limit}",
    "fast": "it sent faster than {rate} messages a second",
}


class Admission:
    """The gate between a fleet's traffic and one process's agents: size, rate, and the warnings for what it drops.

    Args:
        warn: called with each warning's text (from the callback's thread; the
            transport passes something thread-safe, such as ``Engine.warn_later``).
        max_bytes: the largest payload taken (None: no limit).
        rate: a sender's average allowance, messages a second (None: no limit).
        burst: how many messages a sender may send at once, beyond the average.
        clock: seconds, monotonic (for tests).
    """

    def __init__(self, warn: Callable[[str], None], max_bytes: int | None = MAX_BYTES, rate: float | None = RATE,
                 burst: int = BURST, clock: Callable[[], float] = time.monotonic):
        if max_bytes is not None and max_bytes <= 0:
            raise ValueError("the message size limit must be a positive number of bytes")
        if rate is not None and rate <= 0:
            raise ValueError("the message rate must be a positive number of messages a second")
        self.warn = warn
        self.max_bytes = max_bytes
        self.rate = rate
        self.burst = max(1, int(burst))
        self._clock = clock
        self._lock = threading.Lock()
        self._buckets: dict[str, list[float]] = {}  # sender -> [tokens, last time] (insertion order: least recent first)
        self._held: dict[tuple[str, str], list] = {}  # (sender, why) -> [drops not said yet, time of the last warning]
        self.dropped = 0

    def take(self, sender: str, size: int) -> bool:
        """Whether a payload of ``size`` bytes from ``sender`` may be read; a drop is counted and warned about."""
        if self.max_bytes is not None and size > self.max_bytes:
            self._drop(sender, "large", f"a message of {size:,} bytes")
            return False
        if self.rate is None:
            return True
        now = self._clock()
        with self._lock:
            bucket = self._buckets.pop(sender, None)  # (popped and put back: the dict's order is the senders' recency)
            if bucket is None:
                if len(self._buckets) >= MAX_SENDERS:
                    del self._buckets[next(iter(self._buckets))]
                bucket = [float(self.burst), now]
            else:
                bucket[0] = min(float(self.burst), bucket[0] + (now - bucket[1]) * self.rate)
                bucket[1] = now
            self._buckets[sender] = bucket
            if bucket[0] >= 1.0:
                bucket[0] -= 1.0
                return True
        self._drop(sender, "fast", "a message")
        return False

    def refuse(self, sender: str, why: str, what: str = "a message") -> None:
        """Count and warn about a payload the transport could not take from ``sender`` (``why`` in plain words)."""
        self._drop(sender, why, what)

    def _drop(self, sender: str, why: str, what: str) -> None:
        reason = self._reason(why)
        now = self._clock()
        with self._lock:
            self.dropped += 1
            key = (sender, why)
            held = self._held.get(key)
            if held is None:
                if len(self._held) >= MAX_SENDERS:
                    del self._held[next(iter(self._held))]
                self._held[key] = [0, now]
                text = f"dropped {what} from {sender}: {reason}"
                if why == "fast":
                    text += "; more are dropped while it keeps that pace"
            else:
                held[0] += 1
                if now - held[1] < WARN_EVERY:
                    return
                text = _summary(held[0], sender, reason, now - held[1])
                held[0], held[1] = 0, now
        self._say(text)

    def close(self) -> list[str]:
        """What was dropped and not said yet, as warnings for the closing node to say (on its own thread)."""
        with self._lock:
            left = [(key, held) for key, held in self._held.items() if held[0]]
            self._held.clear()
            now = self._clock()
        return [_summary(count, sender, self._reason(why), now - since) for (sender, why), (count, since) in left]

    def _reason(self, why: str) -> str:
        """A drop's reason in plain words: ``why`` itself, or what ``large`` and ``fast`` stand for."""
        return _WHY.get(why, "{why}").format(limit=_size(self.max_bytes), rate=_count(self.rate), why=why)

    def _say(self, text: str) -> None:
        try:
            self.warn(text)
        except Exception:  # noqa: BLE001 - a broken warning must not take the callback's thread down
            pass


def _summary(count: int, sender: str, reason: str, seconds: float) -> str:
    return f"dropped {count:,} more message{'s' if count != 1 else ''} from {sender} in {seconds:.1f} s: {reason}"


def _size(n: int | None) -> str:
    if n is None:
        return "no limit"
    if n >= 1_000_000 and n % 1_000_000 == 0:
        return f"the limit of {n // 1_000_000} MB"
    return f"the limit of {n:,} bytes"


def _count(rate: float | None) -> str:
    if rate is None:
        return "any number of"
    return f"{rate:,.0f}" if rate == int(rate) else f"{rate:,}"
