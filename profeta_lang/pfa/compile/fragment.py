"""Checking a file that is an include fragment: as part of the program that includes it.

A fragment (``programs/fleet_aisle.pfa``, pulled in by ``include
"fleet_aisle.pfa"``) uses names its includer declares or imports; compiled
on its own it would show an error for each of them. :func:`check_file`,
what ``profeta check`` and the language server both call, reads a file so:

1. the file is compiled alone, as a program of its own. Nothing found:
   that is the answer (a program that is also included, as
   ``forklift.pfa`` is by ``fleet_forklift.pfa``, is checked as itself);
2. else the ``.pfa`` files that include it are looked for
   (:func:`includers`): anywhere under the top of its project, else in its
   own folder; nobody includes it: step 1's findings stand;
3. else it is compiled through its includers, one at a time (direct
   includers first, then theirs; same folder first, then by path) until one
   leaves no finding in the file; the findings kept are those whose span is
   in the file or in a file it includes. An includer with a syntax error of
   its own is passed over: the checks of a program that does not parse are
   not run, so it would hide the file's mistakes;
4. the reading with fewer findings in the file wins (fewer errors, then
   fewer warnings); alone wins a tie, so an error that is one alone and
   through the includer is reported where it is, without naming an
   includer.

The file keeps the name it was given in every finding.
"""

from __future__ import annotations

import os
from collections import deque
from dataclasses import dataclass, replace
from pathlib import Path

from ...core.errors import Diagnostic, Severity
from ..syntax import tree as S
from ..syntax.parser import parse
from .compiler import compile_file
from .load import Loader
from .model import Compiled

__all__ = ["Checked", "check_file", "includers"]

#: Includers tried at most (each is a compile of its whole program).
MAX_INCLUDERS = 4
#: Files looked at at most when searching for includers (the search stops there).
MAX_FILES = 2000
_PROJECT_MARKS = (".git", "pyproject.toml", "setup.py", "setup.cfg")
_SKIPPED_DIRS = {"node_modules", "__pycache__", "site-packages", "build", "dist"}


@dataclass
class Checked:
    """One file's check: what to report for it, and the compile that found it."""

    path: str
    """The file checked, as given."""
    result: Compiled
    """The compile the findings come from: the file's own, or its includer's program."""
    diagnostics: list[Diagnostic]
    """The findings in the file and in what it includes (all of ``result``'s when checked alone)."""
    files: tuple[str, ...]
    """The files those findings may be in: the file (as given) and those it includes (as ``result`` names them)."""
    includer: str | None = None
    """The file it was checked through (relative when ``path`` is), or None when checked alone."""


def check_file(
    path: str, text: str | None = None, *, run_imports: bool = False, overrides: dict[str, str] | None = None
) -> Checked:
    """Check ``path`` alone, or as part of a file that includes it when that reads it better (module doc).

    ``text`` replaces the file's content, ``overrides`` maps resolved paths
    to the text of other files (an editor's unsaved buffers), as in
    :func:`~.compiler.compile_file`.
    """
    alone = compile_file(path, text, run_imports=run_imports, overrides=overrides)
    best = Checked(path, alone, list(alone.diagnostics), tuple(alone.files))
    score = _score(best.diagnostics)
    if score == (0, 0):
        return best
    key = str(Path(path).resolve())
    given = dict(overrides or {})
    if text is not None:
        given[key] = text
    for includer in includers(path, given)[:MAX_INCLUDERS]:
        result = compile_file(includer, run_imports=run_imports, overrides=given)  # its own text among them
        files = _reached(result, key)
        if not files:
            continue  # the include is in a branch of an `if` not taken
        if any(d.code == "syntax" and (d.span is None or _key(d.span.file) not in files) for d in result.diagnostics):
            continue  # the includer does not parse: its program is not checked (compiler.py), nor the file in it
        found = [_named(d, key, path) for d in result.diagnostics if d.span is not None and _key(d.span.file) in files]
        if _score(found) < score:
            named = tuple(path if _key(f) == key else f for f in result.files if _key(f) in files)
            best, score = Checked(path, result, found, named, includer), _score(found)
            if score == (0, 0):
                break
    return best


def _score(diagnostics: list[Diagnostic]) -> tuple[int, int]:
    errors = sum(1 for d in diagnostics if d.severity is Severity.ERROR)
    return errors, sum(1 for d in diagnostics if d.severity is Severity.WARNING)


def _key(file: str) -> str:
    return file if file.startswith("<") else str(Path(file).resolve())


def _reached(result: Compiled, key: str) -> set[str]:
    """``key`` and the files it includes, directly or not, in ``result`` (resolved); empty when not there."""
    if key not in map(_key, result.files):
        return set()
    edges: dict[str, list[str]] = {}
    for ref in result.index.refs if result.index is not None else ():
        if ref.kind == "include" and ref.scope:
            edges.setdefault(_key(ref.span.file), []).append(_key(ref.scope))
    seen, queue = set(), deque([key])
    while queue:
        file = queue.popleft()
        if file not in seen:
            seen.add(file)
            queue.extend(edges.get(file, ()))
    return seen


def _named(d: Diagnostic, key: str, path: str) -> Diagnostic:
    """``d`` naming the checked file as it was given (the includer's compile names it resolved)."""
    if d.span is not None and d.span.file != path and _key(d.span.file) == key:
        d = replace(d, span=replace(d.span, file=path))
    if d.origin is not None and d.origin.file != path and _key(d.origin.file) == key:
        d = replace(d, origin=replace(d.origin, file=path))
    return d


# ---------------------------------------------------------------- finding includers


def includers(path: str, overrides: dict[str, str] | None = None) -> list[str]:
    """The ``.pfa`` files whose ``include`` lines lead to ``path``: direct includers first, then theirs.

    Looked for under the top of ``path``'s project (the nearest folder above
    it with ``.git``, ``pyproject.toml``, ``setup.py`` or ``setup.cfg``), else
    in ``path``'s own folder only; hidden folders and virtual
    environments are skipped. An include is resolved as the loader resolves
    it (relative to the including file, a bare name also in the standard
    library). Within a level: same folder first, then by path. The paths are
    relative to the working folder when ``path`` is, else absolute.
    ``overrides`` (resolved path -> text) stand for files' content.
    """
    if path.startswith("<"):
        return []
    key = _key(path)
    texts = dict(overrides or {})
    name_of = os.path.relpath if not os.path.isabs(path) else str
    pool = {_key(str(f)): name_of(str(f)) for f in _pfa_files(Path(os.path.abspath(path)))}
    read: dict[str, _Candidate] = {}
    out: list[str] = []
    level, seen = [key], {key}
    while level:
        found = []
        for target in level:
            stem = Path(target).stem
            for candidate, name in pool.items():
                if candidate in seen:
                    continue
                if candidate not in read:
                    read[candidate] = _Candidate(name, texts.get(candidate))
                if target in read[candidate].targets(stem):
                    found.append(candidate)
                    seen.add(candidate)
        here = str(Path(key).parent)
        found.sort(key=lambda k: (str(Path(k).parent) != here, pool[k]))
        out.extend(pool[k] for k in found)
        level = found
    return out


class _Candidate:
    """A file that may include the fragment: its text read once, its includes parsed once, when needed."""

    def __init__(self, name: str, text: str | None) -> None:
        if text is None:
            try:
                text = Path(name).read_text(encoding="utf-8", errors="replace")
            except OSError:
                text = ""
        self.name = name
        self.text = text if "include" in text else ""
        self._targets: set[str] | None = None

    def targets(self, stem: str) -> set[str]:
        """The resolved files its ``include`` lines name (none read unless its text mentions ``stem``)."""
        if stem not in self.text:
            return set()
        if self._targets is None:
            tree, _ = parse(self.text, self.name)
            self._targets = set()
            for st in _includes(tree.statements if tree is not None else ()):
                found = Loader._include_candidates(st.target.value, self.name)  # the loader's own resolution
                if found:
                    self._targets.add(str(found[0].resolve()))
        return self._targets


def _includes(statements: tuple):
    for st in statements:
        if isinstance(st, S.Include):
            yield st
        elif isinstance(st, S.If):
            for _cond, _span, lines in st.branches:
                yield from _includes(lines)


def _pfa_files(path: Path) -> list[Path]:
    """The ``.pfa`` files an includer of ``path`` (absolute) may be among, see :func:`includers`."""
    folder = path.parent
    top = _project_top(folder)
    out: list[Path] = []
    for here, dirs, names in os.walk(top or folder):
        dirs[:] = [] if top is None else sorted(
            d for d in dirs
            if not d.startswith(".") and d not in _SKIPPED_DIRS and not (Path(here) / d / "pyvenv.cfg").exists()
        )
        out.extend(Path(here) / n for n in sorted(names) if n.endswith(".pfa"))
        if len(out) >= MAX_FILES:
            break
    return out


def _project_top(folder: Path) -> Path | None:
    for candidate in [folder, *folder.parents]:
        if candidate == Path.home() or candidate == Path(candidate.anchor):
            return None  # not a project: never search a whole home folder or disk
        if any((candidate / mark).exists() for mark in _PROJECT_MARKS):
            return candidate
    return None
