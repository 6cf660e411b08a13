"""Checking open documents off the thread that answers requests, the newest text first.

A check of a big file takes seconds; done on the server's one thread it
held every request behind it (a hover on another file waited 32 s behind a
16,000-line broken file). Here checks run on one worker thread, one at a
time, while the event loop goes on answering: a request on another file is
answered from that file's last check at once, a request on the document
being checked waits for it at most :data:`FRESH_WAIT` seconds and is then
answered from the document's last check.

A check waiting for its turn (or for the typing to pause) is dropped when
a newer text comes; one already compiling cannot be stopped (the compiler
is plain Python on another thread), but its findings, superseded, are not
published, and the newest text is checked as soon as it ends.
"""

from __future__ import annotations

import asyncio
import sys
from concurrent.futures import ThreadPoolExecutor
from typing import Callable

from ..pfa.compile.fragment import Checked
from ..pfa.compile.model import Compiled
from .session import Session

__all__ = ["Checker", "FRESH_WAIT"]

#: How long a request on a document being checked waits for that check before it is answered from the last one.
FRESH_WAIT = 0.5


class Checker:
    """Schedules the checks of ``session``'s documents on a worker thread; ``publish(root, checked)`` on the loop."""

    def __init__(self, session: Session, publish: Callable[[str, Checked], None]):
        self.session = session
        self.publish = publish
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="profeta-check")
        self._tasks: dict[str, asyncio.Task] = {}
        self._running: set[str] = set()

    def schedule(self, path: str, delay: float = 0.0) -> None:
        """Check again, after ``delay`` seconds, every open document ``path`` touches."""
        for root in self.session.affected(path):
            self._schedule(root, delay)

    def _schedule(self, root: str, delay: float) -> asyncio.Task:
        task = self._tasks.get(root)
        if task is not None and not task.done():
            if root in self._running:
                return task  # compiling an older text: it finds itself superseded and checks the newest next
            task.cancel()  # still waiting for its turn with an older text: dropped
        task = self._tasks[root] = asyncio.get_running_loop().create_task(self._check(root, delay))
        return task

    async def _check(self, root: str, delay: float) -> None:
        if delay:
            await asyncio.sleep(delay)
        loop = asyncio.get_running_loop()
        while root in self.session.texts:
            self._running.add(root)
            try:
                checked, current = await loop.run_in_executor(self._pool, self.session.check_now, root)
            except Exception as exc:  # noqa: BLE001 - a compiler bug: said, and the server goes on
                print(f"profeta lsp: checking {root} failed: {type(exc).__name__}: {exc}", file=sys.stderr, flush=True)
                return
            finally:
                self._running.discard(root)
            if current:
                if root in self.session.texts:
                    self.publish(root, checked)
                return
            # superseded while it compiled: its findings are not published; the newest text is checked now

    async def fresh(self, path: str) -> Compiled | None:
        """The compile of ``path`` to answer a request from: its newest text's when ready in time, else its last."""
        key = Session.key(path)
        loop = asyncio.get_running_loop()
        if key not in self.session.texts:  # a file that is not open: compiled on the worker like the others
            return await loop.run_in_executor(self._pool, self.session.result, key)
        if key.endswith(".asl"):
            await self._others_checked(key, loop)
        with self.session.lock:
            ready = key in self.session.results and key not in self.session.stale
            have = key in self.session.results
        if not ready:
            deadline = loop.time() + FRESH_WAIT if have else None
            while True:
                task = self._tasks.get(key)
                if task is None or task.done() or key not in self._running:
                    task = self._schedule(key, 0.0)  # asked for now: no waiting for the typing to pause
                timeout = None if deadline is None else max(0.0, deadline - loop.time())
                done, _ = await asyncio.wait({task}, timeout=timeout)  # the check goes on if the request is cancelled
                if not done or not task.cancelled():
                    break  # checked, or answered from the last check (of an older text)
                # dropped for a newer text that came meanwhile: that one's check is waited for
        return self.session.results.get(key)

    async def _others_checked(self, key: str, loop: asyncio.AbstractEventLoop) -> None:
        """Wait (at most :data:`FRESH_WAIT`) for the other open ``.asl`` documents' pending checks.

        An included ``.asl`` file's index holds its open includers' plans, but
        which files a document includes is known only once it is checked: an
        includer opened just before a request on the included file marks that
        file stale only when its own check runs (Session._check_asl), so the
        request waits for it rather than answer from the index without it.
        """
        pending = {task for root, task in self._tasks.items()
                   if root != key and root.endswith(".asl") and not task.done()}
        if pending:
            await asyncio.wait(pending, timeout=FRESH_WAIT)

    def shutdown(self) -> None:
        """Stop taking checks; one compiling is left to end on its own."""
        for task in self._tasks.values():
            task.cancel()
        self._pool.shutdown(wait=False, cancel_futures=True)
