"""Golden files: a run's log or trace compared with a stored copy; ``--profeta-update`` rewrites them.

:func:`check_golden` is what the ``profeta`` fixture's ``golden()`` calls.
A mismatch raises :class:`GoldenMismatch` whose message is a unified diff
(expected, then this run), cut after :data:`MAX_DIFF_LINES` lines.
:func:`normalise_paths` makes a trace independent of where the project is
checked out.
"""

from __future__ import annotations

import difflib
import re
from pathlib import Path

__all__ = ["GoldenMismatch", "check_golden", "normalise_paths", "MAX_DIFF_LINES"]

#: Lines of diff shown before it is cut.
MAX_DIFF_LINES = 60


class GoldenMismatch(AssertionError):
    """A run differs from its golden file (or the file is missing)."""


def check_golden(path: Path | str, actual: str, *, update: bool = False) -> str | None:
    """Compare ``actual`` with the file at ``path``; rewrite it instead when ``update``.

    Returns ``"created"`` or ``"updated"`` when it wrote the file, None when
    it matched. Raises :class:`GoldenMismatch` with a readable diff otherwise.
    """
    path = Path(path)
    old = path.read_text(encoding="utf-8") if path.exists() else None
    if update:
        if old == actual:
            return None
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(actual, encoding="utf-8")
        return "created" if old is None else "updated"
    if old is None:
        raise GoldenMismatch(f"no golden file {path}: run `pytest --profeta-update` to write it from this run")
    if old == actual:
        return None
    diff = list(difflib.unified_diff(old.splitlines(), actual.splitlines(), f"{path} (expected)", "this run", lineterm=""))
    shown = diff[:MAX_DIFF_LINES]
    if len(diff) > len(shown):
        shown.append(f"... {len(diff) - len(shown)} more diff lines")
    if old.rstrip("\n") == actual.rstrip("\n"):
        shown.append("(only the newlines at the end differ)")
    raise GoldenMismatch(f"{path} differs from this run:\n" + "\n".join(shown)
                         + "\n(if this run is right: `pytest --profeta-update` rewrites the golden file)")


_PATH = re.compile(r"(?:[A-Za-z]:)?(?:[^\s\[\]()\"':]*[/\\])+([^\s\[\]()\"'/\\:]+:\d+)")


def normalise_paths(text: str) -> str:
    """``/any/dir/cleaner.pfa:12`` -> ``cleaner.pfa:12`` everywhere in ``text`` (file positions only)."""
    return _PATH.sub(r"\1", text)
