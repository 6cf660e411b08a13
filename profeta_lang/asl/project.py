"""Jason's project files (``.mas2j``): the agents to start, their sources and copies, the environment class.

::

    MAS name {
        infrastructure: Local
        environment: MyEnv(3, "a")
        agents: bob [beliefs="receiver(maria)", goals="start"] #2;
                maria agents/maria.asl;
        aslSourcePath: "src/asl";
    }

An agent's source is ``name.asl`` unless a file is named; it is looked for
as Jason does: in the project's directory, in each ``aslSourcePath``
directory (relative to the project's directory, then to the current one).
What the project does not use (``executionControl``, ``classpath``,
``directives``, an agent's classes, hosts and options other than
``beliefs`` and ``goals``) is a warning, not an error.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedInput

from ..core.errors import Diagnostic, Severity
from ..core.ir import Span
from ..core.report import register_source
from .load import read_text
from .grammar import MAS2J, MAS2J_OPTIONS, MAS2J_TABLES, shipped_parser

__all__ = ["MasProject", "MasResult", "AgentSpec", "EnvironmentSpec", "parse_mas2j"]


@dataclass(frozen=True)
class EnvironmentSpec:
    """``environment: Cls(args)``: the class's name (as written, dotted) and its arguments as Python values."""

    class_name: str
    args: tuple = ()
    span: Span | None = None


@dataclass(frozen=True)
class AgentSpec:
    """One line of ``agents:``: ``name [file] [beliefs="..", goals=".."] #copies``.

    ``source`` is the file found (or, when none is, where it was looked for
    first); ``beliefs`` and ``goals`` are the option texts as written, ``""``
    without them (Jason reads each as a comma-separated list of literals).
    """

    name: str
    source: str
    copies: int = 1
    beliefs: str = ""
    goals: str = ""
    span: Span | None = None
    options: dict = field(default_factory=dict)


@dataclass
class MasProject:
    """A ``.mas2j`` file: the system's name, its environment (or None), its agents in order, its source path."""

    name: str
    path: str
    environment: EnvironmentSpec | None = None
    agents: list[AgentSpec] = field(default_factory=list)
    source_path: list[str] = field(default_factory=list)
    infrastructure: str | None = None


@dataclass
class MasResult:
    """The project (None when the file does not parse) and the findings."""

    project: MasProject | None
    diagnostics: list[Diagnostic] = field(default_factory=list)


@lru_cache(maxsize=1)
def _parser() -> Lark:
    return shipped_parser(MAS2J, MAS2J_TABLES, MAS2J_OPTIONS)  # (its tables shipped, as the .asl grammar's)


def parse_mas2j(path: str) -> MasResult:
    """The project in the ``.mas2j`` file ``path``, each agent's source resolved."""
    text, error = read_text(path)
    if error is not None:
        return MasResult(None, [error])
    register_source(path, text)
    try:
        tree = _parser().parse(text)
    except UnexpectedInput as exc:
        return MasResult(None, [_syntax(exc, path)])
    return _Reader(path).read(tree)


def _syntax(exc: UnexpectedInput, path: str) -> Diagnostic:
    line, column = getattr(exc, "line", 1), getattr(exc, "column", 1)
    token = getattr(exc, "token", None)
    if token is not None and token.type != "$END":
        what = f"unexpected `{token}`"
    elif token is not None:
        what = "the file ends before the project's `}`"
    else:
        what = f"unexpected character `{getattr(exc, 'char', '?')}`"
    hint = "a project is `MAS name { agents: a; b; }`; an agent's line ends with `;`"
    return Diagnostic(Severity.ERROR, what, Span(path, max(line, 1), max(column, 1)), hint, "mas2j-syntax")


def _string(tok: Token) -> str:
    """A string token's text, unquoted and unescaped (``\\"`` is ``"``)."""
    out, i, s = [], 0, str(tok)[1:-1]
    while i < len(s):
        if s[i] == "\\" and i + 1 < len(s):
            out.append({"n": "\n", "t": "\t"}.get(s[i + 1], s[i + 1]))
            i += 2
        else:
            out.append(s[i])
            i += 1
    return "".join(out)


class _Reader:
    def __init__(self, path: str):
        self.path = path
        self.dir = Path(path).parent
        self.diagnostics: list[Diagnostic] = []

    def _span(self, node: Any) -> Span:
        m = node.meta if isinstance(node, Tree) else node
        return Span(self.path, m.line, m.column, m.end_line, m.end_column)

    def _warn(self, message: str, node: Any) -> None:
        self.diagnostics.append(Diagnostic(Severity.WARNING, message, self._span(node), None, "mas2j"))

    def read(self, tree: Tree) -> MasResult:
        name_tok, *sections = tree.children
        project = MasProject(str(name_tok), self.path)
        agents = []
        for s in sections:
            kind = s.data
            if kind == "infrastructure":
                project.infrastructure = self._class(s.children[0])[0]
            elif kind == "environment":
                cls, args = self._class(s.children[0])
                project.environment = EnvironmentSpec(cls, args, self._span(s))
                if len(s.children) > 1:
                    self._warn("an environment's host (`at`) is not used here: it is ignored", s.children[1])
            elif kind == "agents":
                agents.extend(s.children)
            elif kind == "source_path":
                project.source_path.extend(_string(t) for t in s.children)
            else:
                label = {"control": "executionControl", "classpath": "classpath", "directives": "directives"}[kind]
                self._warn(f"`{label}` is not used here: it is ignored", s)
        project.agents = [self._agent(a, project.source_path) for a in agents]
        return MasResult(project, self.diagnostics)

    def _class(self, node: Tree) -> tuple[str, tuple]:
        names = [str(t) for t in node.children if isinstance(t, Token)]
        args: tuple = ()
        for c in node.children:
            if isinstance(c, Tree) and c.data == "arguments":
                args = tuple(self._value(p) for p in c.children)
        return ".".join(names), args

    def _value(self, node: Any) -> Any:
        if isinstance(node, Token):
            if node.type == "STRING":
                return _string(node)
            text = str(node)
            return float(text) if any(ch in text for ch in ".eE") else int(text)
        if node.data == "parameter_list":
            return [self._value(p) for p in node.children]
        cls, args = self._class(node)
        return f"{cls}({', '.join(map(str, args))})" if args else cls

    def _agent(self, node: Tree, source_path: list[str]) -> AgentSpec:
        name = str(node.children[0])
        file = name + ".asl"
        copies, options = 1, {}
        for c in node.children[1:]:
            kind = c.data
            if kind == "file_name":
                parts = [str(t) for t in c.children]
                prefix = parts.pop(0) if c.children[0].type == "PATH" else ""
                file = prefix + parts[0] + ("." + parts[1] if len(parts) > 1 else ".asl")
            elif kind == "options":
                for opt in c.children:
                    key, value = opt.children
                    options[str(key)] = _string(value) if value.type == "STRING" else str(value)
                    if str(key) not in ("beliefs", "goals"):
                        self._warn(f"the agent option `{key}` is not used here: it is ignored", opt)
            elif kind == "copies":
                copies = int(str(c.children[0]))
            else:
                what = {"host": "a host (`at`)", "arch_class": "`agentArchClass`", "agent_class": "`agentClass`",
                        "belief_base_class": "`beliefBaseClass`"}[kind]
                self._warn(f"{what} is not used here: it is ignored", c)
        source = self._find(file, source_path, node)
        return AgentSpec(name, source, copies, options.get("beliefs", ""), options.get("goals", ""),
                         self._span(node), options)

    def _find(self, file: str, source_path: list[str], node: Tree) -> str:
        """Jason's search: the project's directory, then each source directory (from the project's, then the cwd)."""
        file = file.replace("\\", "/")
        if Path(file).is_absolute():
            candidates = [Path(file)]
        else:
            candidates = [self.dir / file]
            for d in source_path:
                if d.startswith("$"):  # a directory inside a jar of Jason's: nothing here
                    continue
                candidates += [self.dir / d / file, Path(d) / file]
        for p in candidates:
            if p.is_file():
                return str(p)
        self.diagnostics.append(
            Diagnostic(
                Severity.ERROR,
                f"cannot find the source `{file}` of the agent `{node.children[0]}`",
                self._span(node),
                "looked in " + ", ".join(sorted({str(p.parent) for p in candidates})),
                "mas2j",
            )
        )
        return str(candidates[0])
