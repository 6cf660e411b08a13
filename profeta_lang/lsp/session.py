"""The server's state, without the protocol: the open documents and each one's compiled program.

Each open ``.pfa`` document is compiled as the root of a program, with the
text of the other open documents in place of their files (an edited,
unsaved include counts); a fragment that another ``.pfa`` file includes,
and that has findings on its own, is compiled as part of its includer, as
``profeta check`` does (:mod:`profeta_lang.pfa.compile.fragment`). Compiling reads
Python modules without running them unless ``run_imports`` is set (the
``importModules`` setting); plans never run.

An open ``.asl`` document (Jason's AgentSpeak) gets ``profeta check``'s
findings for it (:func:`~profeta_lang.asl.check.check_asl`) and an
:class:`~.asl_index.AslIndex` of it and its includes, for hover, completion
and navigation (``asl_*`` modules beside this one); an included ``.asl``
file's index holds the files of its open includers too (its goals' plans
may be there).

The server compiles on a worker thread (:mod:`.checks`) while the requests
are answered on its own: the state here is kept under one lock, held while
it is read or changed, never while a ``.pfa`` file compiles; a compile whose
text changed while it ran is said to be superseded (:meth:`Session.check_now`).
"""

from __future__ import annotations

import sys
import threading
from pathlib import Path

from ..pfa.compile.fragment import Checked, check_file
from ..pfa.compile.model import Compiled
from .asl_index import AslIndex, build_index

__all__ = ["Session"]


class Session:
    """Open documents by path, and the last compile of each."""

    def __init__(self, *, run_imports: bool = False) -> None:
        self.run_imports = run_imports
        self.texts: dict[str, str] = {}
        self.results: dict[str, Compiled] = {}
        self.checks: dict[str, Checked] = {}
        """The last check of each open document: its findings, and the includer it was checked through."""
        self.asl: dict[str, AslIndex] = {}
        """The index of each open ``.asl`` document, as of its last compile."""
        self.stale: set[str] = set()
        """Open documents whose last compile is older than their text (or than an open file they include)."""
        self.generation: dict[str, int] = {}
        """Open document -> how many times its text (or an open file it includes) changed: a compile of an older one is superseded."""
        self.lock = threading.RLock()

    @staticmethod
    def key(path: str) -> str:
        """The form of a path the compiler uses for a file (resolved)."""
        return str(Path(path).resolve())

    def open(self, path: str, text: str) -> list[str]:
        """Record ``text`` for ``path``; the open documents to compile again (``path`` first)."""
        with self.lock:
            self.texts[self.key(path)] = text
            roots = self.affected(path)
            self.stale.update(roots)
            for root in roots:
                self.generation[root] = self.generation.get(root, 0) + 1
            return roots

    def close(self, path: str) -> None:
        key = self.key(path)
        with self.lock:
            self.texts.pop(key, None)
            self.results.pop(key, None)
            self.checks.pop(key, None)
            self.asl.pop(key, None)
            self.stale.discard(key)
            self.generation.pop(key, None)

    def affected(self, path: str) -> list[str]:
        """``path`` (if open) and every open document whose program includes it."""
        key = self.key(path)
        with self.lock:
            out = [key] if key in self.texts else []
            for root, result in self.results.items():
                if root != key and root in self.texts and key in map(self.key, result.files):
                    out.append(root)
            return out

    def compile(self, path: str) -> Compiled:
        """Compile the open document ``path``: as a program's root file, or through its includer (a fragment)."""
        return self.check_now(path)[0].result

    def check_now(self, path: str) -> tuple[Checked, bool]:
        """Check ``path``'s text as it is now; (the check, current).

        Not current: the text (or an open file it includes) changed while it
        was compiled; its findings are not kept (unless there were none yet)
        and ``path`` stays stale.
        """
        key = self.key(path)
        with self.lock:
            is_open = key in self.texts
            text = self.texts.get(key)
            generation = self.generation.get(key, 0)
            overrides = {k: t for k, t in self.texts.items() if k != key}
            if key.endswith(".asl"):  # the .asl index reads and writes the other indexes: all under the lock
                return self._keep(key, self._check_asl(key, text), is_open, generation)
        if text is None:
            text = Path(key).read_text(encoding="utf-8", errors="replace")
        checked = check_file(key, text, run_imports=self.run_imports, overrides=overrides)
        with self.lock:
            return self._keep(key, checked, is_open, generation)

    def _keep(self, key: str, checked: Checked, was_open: bool, generation: int) -> tuple[Checked, bool]:
        current = self.generation.get(key, 0) == generation and (key in self.texts) == was_open
        if current or (key not in self.results and key in self.texts):
            self.checks[key] = checked
            self.results[key] = checked.result
        if current:
            self.stale.discard(key)
        return checked, current

    def _check_asl(self, key: str, text: str | None) -> Checked:
        """Jason's AgentSpeak: its diagnostics (docs/jason.md) and its index; no .pfa program."""
        from dataclasses import replace

        from ..asl.check import check_asl

        if text is None:
            text = Path(key).read_text(encoding="utf-8", errors="replace")
        found = check_asl(key, text=text)  # first: the index then finds the file's tree parsed (parse_tree's cache)
        index = self.asl[key] = build_index(key, self._asl_text)
        own = tuple(index.files)  # the diagnostics' files: the program's own
        for file in own[1:]:  # an open file this one includes: made again, to see this one's plans too
            if file in self.asl and key not in self.asl[file].files:
                self.stale.add(file)
        for other, theirs in list(self.asl.items()):  # an included file sees its open includers' plans and beliefs
            if other != key and key in theirs.files:
                for file, found_there in theirs.files.items():
                    index.files.setdefault(file, found_there)
        empty = check_file(key, "", run_imports=False, overrides={})
        files = tuple(index.files)  # an edit of any of them makes this index again (affected)
        return replace(empty, result=replace(empty.result, files=files), diagnostics=found, files=own, includer=None)

    def _asl_text(self, path: str) -> str | None:
        key = self.key(path)
        if key in self.texts:
            return self.texts[key]
        try:
            return Path(key).read_text(encoding="utf-8", errors="replace").removeprefix("\ufeff")
        except OSError:
            return None

    def asl_index(self, path: str) -> AslIndex:
        """The index of the ``.asl`` file ``path``'s current text (and its includes), made now when out of date."""
        key = self.key(path)
        self.result(key)
        return self.asl[key]

    def check(self, path: str) -> Checked:
        """The check of ``path``'s current text (compiling it now when the last one is out of date)."""
        self.result(path)
        return self.checks[self.key(path)]

    def result(self, path: str) -> Compiled:
        """The compile of ``path``'s current text (compiling it now when the last one is out of date)."""
        key = self.key(path)
        with self.lock:
            found = self.results.get(key)
            if found is not None and key not in self.stale:
                return found
        return self.compile(key)

    def text(self, path: str) -> str:
        """The text of ``path``: the open document's, else the file's ("" when unreadable)."""
        key = self.key(path)
        if key in self.texts:
            return self.texts[key]
        try:
            return Path(key).read_text(encoding="utf-8", errors="replace")
        except OSError:
            return ""

    def reload_modules(self) -> int:
        """Forget the imported Python modules of the open programs' folders; how many were dropped.

        With ``run_imports`` the next compile imports them again, so an edited
        module is picked up. (Without it every compile reads them afresh.)
        """
        folders = {str(Path(k).parent) for k in self.texts}
        gone = []
        for name, module in list(sys.modules.items()):
            file = getattr(module, "__file__", None)
            if file and any(str(Path(file).resolve()).startswith(f + "/") for f in folders):
                gone.append(name)
        for name in gone:
            del sys.modules[name]
        with self.lock:
            self.stale.update(self.texts)
            for key in self.texts:
                self.generation[key] = self.generation.get(key, 0) + 1
        return len(gone)
