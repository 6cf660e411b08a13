"""The inspector's memory of a run: :class:`Timeline`, a bounded buffer of per-cycle :class:`Frame` s.

A frame holds what one cycle left: its time, stage, queue, decision and
intentions (already JSON-able), and its *belief delta* (what the cycle added,
replaced and removed). The beliefs themselves are kept twice only: as they
were before the oldest frame held (the *base*) and as they are after the
newest (*now*). The beliefs at the end of cycle ``k`` are the base with the
deltas of the frames up to ``k`` applied, from the nearest *checkpoint* (a
copy of the beliefs, made whenever the deltas since the last one add up to as
many changes as there are beliefs, at least 256: checkpoints never cost more
memory than the deltas they span, and a look-up applies at most that many
changes). When the buffer is full, the oldest
frame's delta goes into the base and the frame is dropped, so memory is
bounded by the buffer size (and the number of beliefs), whatever the run's
length. A recording's timeline is unbounded (``limit=None``).

Belief keys: a singleton is keyed by its name (it has one instance, R04),
any other belief by ``(name, frozen args)``. An entry is
``(name, args, kind value, sender or None)``. A delta maps a key to its
entry at the end of the cycle, or to None when the cycle removed it.

Not thread-safe by itself: the :class:`~profeta_lang.inspect.control.Inspector`
holds its lock around every call.
"""

from __future__ import annotations

from collections import deque
from typing import Any

__all__ = ["Frame", "Timeline"]


class Frame:
    """What one cycle of one agent left (see the module's docstring); frozen once appended."""

    __slots__ = ("cycle", "time", "stage", "halted", "delta", "changed", "removed", "events", "decision",
                 "intentions")

    def __init__(self, cycle: int, time: float, stage: str | None, halted: bool, delta: dict, changed: dict,
                 removed: list, events: list, decision: dict | None, intentions: list):
        self.cycle = cycle
        self.time = time
        self.stage = stage
        self.halted = halted
        self.delta = delta  # key -> entry, or None: removed
        self.changed = changed  # key -> "added" | "replaced" (present at the cycle's end)
        self.removed = removed  # entries the cycle removed (absent at its end)
        self.events = events
        self.decision = decision
        self.intentions = intentions


def apply_delta(beliefs: dict, delta: dict) -> None:
    """Apply one frame's belief delta to ``beliefs`` in place."""
    for key, entry in delta.items():
        if entry is None:
            beliefs.pop(key, None)
        else:
            beliefs[key] = entry


class Timeline:
    """The frames of one agent, oldest first, at most ``limit`` of them (None: every one).

    Args:
        limit: how many frames to keep; None keeps all (a recording).
        beliefs: the beliefs before the first frame (the KB when the inspector attached).
    """

    def __init__(self, limit: int | None, beliefs: dict | None = None):
        if limit is not None and limit < 1:
            raise ValueError("a timeline keeps at least one frame")
        self.limit = limit
        self._frames: deque[Frame] = deque()
        self._base: dict[Any, tuple] = dict(beliefs or {})
        self._now: dict[Any, tuple] = dict(self._base)
        self._dropped = 0  # frames folded into the base: the serial number of frames[0]
        self._checkpoints: list[tuple[int, dict]] = []  # (serial of a frame, the beliefs at its end), oldest first
        self._since = 0  # changes since the last checkpoint

    def append(self, frame: Frame) -> None:
        """Add the newest frame; past the limit, the oldest is folded into the base and dropped."""
        delta = frame.delta
        frames = self._frames
        frames.append(frame)
        if delta:
            now = self._now
            apply_delta(now, delta)
            self._since += len(delta)
            if self._since >= 256 and self._since >= len(now):
                self._checkpoints.append((self._dropped + len(frames) - 1, dict(now)))
                self._since = 0
        if self.limit is not None and len(frames) > self.limit:
            old = frames.popleft().delta
            self._dropped += 1
            if old:
                apply_delta(self._base, old)
            checkpoints = self._checkpoints
            while checkpoints and checkpoints[0][0] < self._dropped:  # older than the base: of no more use
                checkpoints.pop(0)

    def __len__(self) -> int:
        return len(self._frames)

    @property
    def first_cycle(self) -> int | None:
        """The oldest cycle held (None: no frame yet)."""
        return self._frames[0].cycle if self._frames else None

    @property
    def last_cycle(self) -> int | None:
        """The newest cycle held (None: no frame yet)."""
        return self._frames[-1].cycle if self._frames else None

    def latest(self) -> Frame | None:
        """The newest frame, or None."""
        return self._frames[-1] if self._frames else None

    def _index(self, cycle: int) -> int:
        frames = self._frames
        if not frames:
            raise ValueError(f"cycle {cycle} is not in the timeline: it holds no cycle yet")
        first, last = frames[0].cycle, frames[-1].cycle
        if not first <= cycle <= last:
            raise ValueError(f"cycle {cycle} is not in the timeline: it holds cycles {first} to {last}")
        i = cycle - first  # cycles follow one another, so the index is a subtraction...
        if 0 <= i < len(frames) and frames[i].cycle == cycle:
            return i
        for i, f in enumerate(frames):  # ...unless a cycle is missing (never, but stay right)
            if f.cycle == cycle:
                return i
        raise ValueError(f"cycle {cycle} is not in the timeline")

    def frame(self, cycle: int | None = None) -> Frame:
        """The frame of ``cycle`` (None: the newest); ValueError outside the buffer."""
        if cycle is None:
            if not self._frames:
                raise ValueError("the timeline holds no cycle yet")
            return self._frames[-1]
        return self._frames[self._index(cycle)]

    def beliefs(self, cycle: int | None = None) -> dict:
        """A copy of the beliefs at the end of ``cycle`` (None: the newest); ValueError outside the buffer."""
        if cycle is None or (self._frames and cycle == self._frames[-1].cycle):
            if cycle is not None:
                self._index(cycle)
            return dict(self._now)
        i = self._index(cycle)
        serial = self._dropped + i
        start, out = -1, None  # the index of the frame whose end `out` holds (-1: the base)
        checkpoints = self._checkpoints
        lo, hi = 0, len(checkpoints)
        while lo < hi:  # the last checkpoint at or before the frame
            mid = (lo + hi) // 2
            if checkpoints[mid][0] <= serial:
                lo = mid + 1
            else:
                hi = mid
        if lo:
            start, out = checkpoints[lo - 1][0] - self._dropped, checkpoints[lo - 1][1]
        out = dict(self._base if out is None else out)
        frames = self._frames
        for k in range(start + 1, i + 1):
            delta = frames[k].delta
            if delta:
                apply_delta(out, delta)
        return out

    def frames_between(self, first: int, last: int) -> list[Frame]:
        """The frames of cycles ``first`` to ``last`` that the buffer holds, oldest first."""
        return [f for f in self._frames if first <= f.cycle <= last]
