"""The language server on pygls: each request is a thin reading of the compiler's result.

Started by ``profeta lsp`` (stdio). Settings, given as ``initializationOptions``
(or the ``profeta`` section of the client's configuration):

``importModules`` (default false)
    import the Python modules the ``.pfa`` files name, running their
    top-level code, instead of reading them with ``ast``. Plans never run.
    After editing such a module, run the command ``profeta.reloadModules``
    (or save a ``.pfa`` file): the modules are imported again.

A ``.asl`` file (Jason's AgentSpeak) is answered by the ``asl_*`` modules,
from the session's index of it (:meth:`Session.asl_index`); each request
below says which reading it takes.
"""

from __future__ import annotations

import asyncio
import sys
import threading
from typing import Any, BinaryIO

from lsprotocol import types as T
from pygls.lsp.server import LanguageServer

from .. import __version__
from ..pfa.syntax.fmt import format_text
from . import asl_navigate, navigate
from .asl_outline import ASL_TRIGGERS
from .asl_outline import complete as asl_complete
from .asl_outline import document_symbols as asl_symbols
from .complete import complete
from .convert import Lines, path_of, uri_of
from .checks import Checker
from .diagnostics import by_file
from .framing import serve_stdio
from .outline import LEGEND, document_symbols, semantic_tokens
from .positions import Codec
from .session import Session

__all__ = ["build_server", "serve"]

RELOAD_COMMAND = "profeta.reloadModules"
_PFA_TRIGGERS = ['"', "(", " ", ","]
DEBOUNCE_SECONDS = 0.15


class ProfetaServer(LanguageServer):
    """pygls's server with the program session and the negotiated position encoding."""

    def __init__(self) -> None:
        super().__init__("profeta", __version__)
        self.session = Session()
        self.codec = Codec("utf-16")
        self.checker = Checker(self.session, self.published_check)
        """Checks the documents on a worker thread (:mod:`.checks`); requests are answered meanwhile."""
        self.published: dict[str, set[str]] = {}
        """Root path -> the files its last publication covered (to clear those it no longer reaches)."""
        self.through: dict[str, str | None] = {}
        """Root path -> the includer its last check went through (:mod:`profeta_lang.pfa.compile.fragment`)."""

    def start_io(self, stdin: BinaryIO | None = None, stdout: BinaryIO | None = None) -> None:
        """Serve on stdin/stdout, reading frames with :mod:`.framing` (a bad frame is answered, not fatal)."""
        self._stop_event = threading.Event()
        self.protocol.set_writer(_Writer(stdout or sys.stdout.buffer))
        try:
            asyncio.run(serve_stdio(self, stdin or sys.stdin.buffer, self._stop_event))
        except BrokenPipeError:  # the client went away
            pass
        except (KeyboardInterrupt, SystemExit):
            pass
        finally:
            self.shutdown()

    def lines(self, path: str) -> Lines:
        return Lines(self.session.text(path), self.codec)

    def analyse(self, path: str, delay: float = 0.0) -> None:
        """Check again (on the checker's thread) every open program ``path`` touches; their diagnostics are published."""
        self.checker.schedule(path, delay)

    def shutdown(self) -> None:
        self.checker.shutdown()
        super().shutdown()

    def published_check(self, root: str, checked: Any) -> None:
        """Publish the diagnostics of ``root``'s newest check (on the event loop's thread)."""
        if checked.includer != self.through.get(root):
            self.through[root] = checked.includer
            if checked.includer is not None:  # said once, in the client's log, as `profeta check` says it
                self.window_log_message(T.LogMessageParams(
                    T.MessageType.Info, f"{root}: checked as included by {checked.includer}"))
        found = by_file(checked, self.lines)
        # An open document publishes its own findings; an included file only when it is not open.
        files = {f for f in found if f == root or f not in self.session.texts}
        for stale in self.published.get(root, set()) - files:
            self._publish(stale, [])
        for file in files:
            self._publish(file, found[file])
        self.published[root] = files

    def _publish(self, path: str, diagnostics: list) -> None:
        self.text_document_publish_diagnostics(T.PublishDiagnosticsParams(uri=uri_of(path), diagnostics=diagnostics))


class _Writer:
    """pygls's writer over a binary stream: each message flushed as written."""

    def __init__(self, stream: BinaryIO):
        self._stream = stream

    def close(self) -> None:
        self._stream.close()

    def write(self, data: bytes) -> None:
        self._stream.write(data)
        self._stream.flush()


def is_asl(path: str) -> bool:
    """True for Jason's AgentSpeak (its features are the ``asl_*`` modules), false for ``.pfa``."""
    return path.endswith(".asl")


def _settings(options: Any) -> dict:
    if isinstance(options, dict):
        inner = options.get("profeta", options)
        return inner if isinstance(inner, dict) else {}
    return {}


def build_server() -> ProfetaServer:
    """A server with every feature registered (not started)."""
    server = ProfetaServer()

    @server.feature(T.INITIALIZE)
    def initialize(ls: ProfetaServer, params: T.InitializeParams) -> None:
        ls.session.run_imports = bool(_settings(params.initialization_options).get("importModules", False))

    @server.feature(T.INITIALIZED)
    def initialized(ls: ProfetaServer, params: T.InitializedParams) -> None:
        caps = getattr(ls, "server_capabilities", None)
        encoding = getattr(caps, "position_encoding", None) or "utf-16"
        ls.codec = Codec(str(getattr(encoding, "value", encoding)))

    @server.feature(T.TEXT_DOCUMENT_DID_OPEN)
    def did_open(ls: ProfetaServer, params: T.DidOpenTextDocumentParams) -> None:
        path = path_of(params.text_document.uri)
        ls.session.open(path, params.text_document.text)
        ls.analyse(path)

    @server.feature(T.TEXT_DOCUMENT_DID_CHANGE)
    def did_change(ls: ProfetaServer, params: T.DidChangeTextDocumentParams) -> None:
        path = path_of(params.text_document.uri)
        doc = ls.workspace.get_text_document(params.text_document.uri)
        ls.session.open(path, doc.source)
        # While the user types, check once the changes pause (a newer change drops the waiting
        # check); a request (hover...) in between has the current text checked at once.
        ls.analyse(path, DEBOUNCE_SECONDS)

    @server.feature(T.TEXT_DOCUMENT_DID_SAVE)
    def did_save(ls: ProfetaServer, params: T.DidSaveTextDocumentParams) -> None:
        if ls.session.run_imports:
            ls.session.reload_modules()
        ls.analyse(path_of(params.text_document.uri))

    @server.feature(T.TEXT_DOCUMENT_DID_CLOSE)
    def did_close(ls: ProfetaServer, params: T.DidCloseTextDocumentParams) -> None:
        path = path_of(params.text_document.uri)
        ls.session.close(path)
        for file in ls.published.pop(Session.key(path), set()):
            ls._publish(file, [])

    @server.command(RELOAD_COMMAND)
    def reload_modules(ls: ProfetaServer, *args: Any) -> int:
        dropped = ls.session.reload_modules()
        for root in list(ls.session.texts):
            ls.analyse(root)
        return dropped

    async def reading(ls: ProfetaServer, path: str) -> Any:
        """What a request on ``path`` reads: its compile, or its index for an .asl file (see asl_navigate).

        From the checker (:mod:`.checks`): a check of another file never holds the request up.
        """
        result = await ls.checker.fresh(path)
        return ls.session.asl.get(Session.key(path)) if is_asl(path) else result

    async def at(ls: ProfetaServer, uri: str, pos: T.Position) -> tuple[str, Any, int, int]:
        """The path, its program (a .pfa compile, or an .asl file's index: see asl_navigate) and the cursor."""
        path = path_of(uri)
        found = await reading(ls, path)
        line, column = ls.lines(path).cursor(pos)
        return path, found, line, column

    @server.feature(T.TEXT_DOCUMENT_HOVER)
    async def hover(ls: ProfetaServer, params: T.HoverParams) -> T.Hover | None:
        path, result, line, column = await at(ls, params.text_document.uri, params.position)
        if is_asl(path):
            text = asl_navigate.hover(result, path, line, column)
        else:
            text = navigate.hover(result, path, line, column, ls.lines(path).line(line - 1))
        if text is None:
            return None
        return T.Hover(contents=T.MarkupContent(kind=T.MarkupKind.Markdown, value=text))

    @server.feature(T.TEXT_DOCUMENT_DEFINITION)
    async def definition(ls: ProfetaServer, params: T.DefinitionParams) -> list[T.Location]:
        path, result, line, column = await at(ls, params.text_document.uri, params.position)
        return (asl_navigate if is_asl(path) else navigate).definition(result, path, line, column, ls.lines)

    @server.feature(T.TEXT_DOCUMENT_REFERENCES)
    async def references(ls: ProfetaServer, params: T.ReferenceParams) -> list[T.Location]:
        path, result, line, column = await at(ls, params.text_document.uri, params.position)
        return (asl_navigate if is_asl(path) else navigate).references(
            result, path, line, column, ls.lines, include_declaration=params.context.include_declaration)

    @server.feature(T.TEXT_DOCUMENT_RENAME)
    async def rename(ls: ProfetaServer, params: T.RenameParams) -> T.WorkspaceEdit | None:
        path, result, line, column = await at(ls, params.text_document.uri, params.position)
        try:
            edits = (asl_navigate if is_asl(path) else navigate).rename(
                result, path, line, column, params.new_name, ls.lines)
        except navigate.RenameRefused as exc:  # (asl_navigate's AslRenameRefused is one)
            ls.window_show_message(T.ShowMessageParams(type=T.MessageType.Warning, message=str(exc)))
            return None
        return T.WorkspaceEdit(changes=edits)

    triggers = _PFA_TRIGGERS + [c for c in ASL_TRIGGERS if c not in _PFA_TRIGGERS]

    @server.feature(T.TEXT_DOCUMENT_COMPLETION, T.CompletionOptions(trigger_characters=triggers))
    async def completion(ls: ProfetaServer, params: T.CompletionParams) -> T.CompletionList:
        path = path_of(params.text_document.uri)
        lines = ls.lines(path)
        line, column = lines.cursor(params.position)
        if is_asl(path):
            items = asl_complete(await reading(ls, path), path, lines, line - 1, column - 1)
            return T.CompletionList(is_incomplete=False, items=items)
        typed = params.context.trigger_character if params.context is not None else None
        if typed is not None and typed not in _PFA_TRIGGERS:  # one of .asl's characters (`.`, `!`...): none of .pfa's
            return T.CompletionList(is_incomplete=False, items=[])
        items = complete(ls.session.results.get(Session.key(path)), lines.lines, line - 1, column - 1)
        return T.CompletionList(is_incomplete=False, items=items)

    @server.feature(T.TEXT_DOCUMENT_SEMANTIC_TOKENS_FULL, LEGEND)
    async def tokens(ls: ProfetaServer, params: T.SemanticTokensParams) -> T.SemanticTokens:
        path = path_of(params.text_document.uri)
        if is_asl(path):
            return T.SemanticTokens(data=[])
        return T.SemanticTokens(data=semantic_tokens(await reading(ls, path), path, ls.lines(path)))

    @server.feature(T.TEXT_DOCUMENT_DOCUMENT_SYMBOL)
    async def symbols(ls: ProfetaServer, params: T.DocumentSymbolParams) -> list[T.DocumentSymbol]:
        path = path_of(params.text_document.uri)
        found = await reading(ls, path)
        if is_asl(path):
            return asl_symbols(found, path, ls.lines(path))
        return document_symbols(found, path, ls.lines(path))

    @server.feature(T.TEXT_DOCUMENT_FORMATTING)
    def formatting(ls: ProfetaServer, params: T.DocumentFormattingParams) -> list[T.TextEdit]:
        path = path_of(params.text_document.uri)
        if is_asl(path):
            return []  # `profeta fmt` formats .pfa only
        text = ls.session.text(path)
        formatted, _errors = format_text(text, path)
        if formatted is None or formatted == text:
            return []  # text that does not parse is left alone; its errors are in the diagnostics
        lines = ls.lines(path)
        last = len(lines.lines) - 1
        end = T.Position(last, lines.codec.to_units(lines.line(last), len(lines.line(last))))
        return [T.TextEdit(T.Range(T.Position(0, 0), end), formatted)]

    return server


def serve() -> None:
    """Run the server on stdin/stdout until the client ends the session."""
    build_server().start_io()
