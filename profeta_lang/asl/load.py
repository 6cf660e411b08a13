"""Reading ``.asl`` files into an :class:`~profeta_lang.engine.asl.program.AslProgram`, includes followed.

``{ include("f.asl") }`` brings in f's beliefs, rules, goals and plans where
the directive stands, as Jason does. The file is looked for next to the file
that includes it, then in each directory of the source path; Jason's
``"$jasonJar/dir/f.asl"`` (a file inside a jar) is looked for as
``dir/f.asl`` and then as ``f.asl`` in the same places. A file that includes
itself, directly or not, is an error at the directive.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable

from lark.exceptions import UnexpectedInput

from ..core.errors import Diagnostic, Severity
from ..core.ir import Span
from ..core.report import register_source
from ..engine.asl.program import AslProgram
from ..engine.asl.stdlib.functions import program_function
from .build import Builder, Include
from .diagnose import syntax_diagnostic
from .errors import BuildError
from .grammar import parse_tree
from .values import FUNCTIONS

__all__ = ["ParseResult", "Loader", "read_text"]


@dataclass
class ParseResult:
    """A parsed program (None when any error was found) and every finding, errors and warnings."""

    program: AslProgram | None
    diagnostics: list[Diagnostic] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """True when the program was read (warnings aside)."""
        return self.program is not None

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.severity is Severity.ERROR]


def read_text(path: str, included_from: Span | None = None) -> tuple[str | None, Diagnostic | None]:
    """The UTF-8 text of ``path`` (a byte-order mark dropped), or an error where it cannot be read."""
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        return None, Diagnostic(Severity.ERROR, f"cannot read `{path}`: {exc.strerror or exc}", included_from)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        head = data[: exc.start].decode("utf-8")
        line = head.count("\n") + 1
        column = len(head) - (head.rfind("\n") + 1) + 1
        register_source(path, data.decode("utf-8", "replace"))
        return None, Diagnostic(
            Severity.ERROR, f"byte 0x{data[exc.start]:02x} here is not UTF-8 text", Span(path, line, column)
        )
    return text.removeprefix("\ufeff"), None


class Loader:
    """One program being read: its source path, its diagnostics, the files being included (for cycles)."""

    def __init__(self, source_path: Iterable[str] = ()):
        self.source_path = [Path(p) for p in source_path]
        self.diagnostics: list[Diagnostic] = []
        self._stack: list[Path] = []
        #: The functions known (Jason's and the program's `register_function`s), shared by its files.
        self.functions = dict(FUNCTIONS)

    def result(self, program: AslProgram) -> ParseResult:
        if any(d.severity is Severity.ERROR for d in self.diagnostics):
            return ParseResult(None, self.diagnostics)
        return ParseResult(program, self.diagnostics)

    def load_file(self, path: str, program: AslProgram, included_from: Span | None = None) -> None:
        text, error = read_text(path, included_from)
        if error is not None:
            self.diagnostics.append(error)
            return
        self._stack.append(Path(path).resolve())
        try:
            self.load_text(text, path, program)
        finally:
            self._stack.pop()

    def load_text(self, text: str, path: str, program: AslProgram) -> None:
        """Add what ``text`` (the file ``path``) holds to ``program``, in source order."""
        register_source(path, text)
        try:
            tree = parse_tree(text)
        except UnexpectedInput as exc:
            self.diagnostics.append(syntax_diagnostic(exc, text, path))
            return
        builder = Builder(path, text, self.functions)
        for child in tree.children:
            try:
                item = builder.component(child)
            except BuildError as exc:
                self.diagnostics.append(Diagnostic(Severity.ERROR, exc.message, exc.span, exc.hint, "asl"))
                continue
            kind = item[0]
            if kind == "belief":
                program.beliefs.append(item[1])
            elif kind == "rule":
                program.rules.append(item[1])
            elif kind == "goal":
                program.goals.append((item[1], item[2]))
            elif kind == "plan":
                program.plans.append(item[1])
            elif kind == "function":
                program.functions[item[1]] = (item[2], item[3])
                program_function(item[1], item[2])  # the agent evaluates it by the rule
            elif kind == "include":
                self._include(item[1], path, program)
        for w in builder.warnings:
            self.diagnostics.append(Diagnostic(Severity.WARNING, w.message, w.span, w.hint, "asl"))

    def _include(self, inc: Include, includer: str, program: AslProgram) -> None:
        found, tried = self.find(inc.file, includer)
        if found is None:
            self.diagnostics.append(
                Diagnostic(
                    Severity.ERROR,
                    f"cannot find `{inc.file}` to include",
                    inc.span,
                    "looked in " + ", ".join(tried) if tried else None,
                    "asl-include",
                )
            )
            return
        if found.resolve() in self._stack:
            chain = " -> ".join(p.name for p in self._stack[self._stack.index(found.resolve()) :] + [found])
            self.diagnostics.append(
                Diagnostic(Severity.ERROR, f"`{inc.file}` includes itself ({chain})", inc.span, None, "asl-include")
            )
            return
        self.load_file(str(found), program, inc.span)

    def find(self, name: str, includer: str) -> tuple[Path | None, list[str]]:
        """Where the file ``name`` that ``includer`` includes is, and the directories looked in."""
        name = name.replace("\\", "/")
        names = [name]
        if name.startswith("$") and "/" in name:  # `$jasonJar/test/inc/f.asl`: a file in one of Jason's jars
            rest = name.split("/", 1)[1]
            names = [rest, rest.rsplit("/", 1)[-1]]
        if Path(names[0]).is_absolute():
            p = Path(names[0])
            return (p if p.is_file() else None), [str(p.parent)]
        base = Path(includer).parent if not includer.startswith("<") else Path(".")
        dirs = [base] + [d for d in self.source_path if d != base]
        for n in names:
            for d in dirs:
                p = d / n
                if p.is_file():
                    return p, []
        return None, [str(d) for d in dirs]
