"""The language server checks off the thread that answers requests (issue 30, item 10): while a big broken
file is checked, a request on another file is answered, and a check superseded by a newer text is not
published. Told by the order in which the client receives things, not by timing.

Needs the `lsp` extra; skipped without it, except in CI (CI=true), where it must run.
"""

from __future__ import annotations

import asyncio
import os
import sys

import pytest

if os.environ.get("CI") != "true":
    pytest.importorskip("pygls")
    pytest.importorskip("pytest_lsp")

import pytest_lsp  # noqa: E402
from lsprotocol import types as T  # noqa: E402
from pytest_lsp import ClientServerConfig, LanguageClient, client_capabilities  # noqa: E402

pytestmark = pytest.mark.asyncio(loop_scope="module")

SERVER = ClientServerConfig(server_command=[sys.executable, "-m", "profeta_lang.lsp"])
#: Lines of a file whose check takes seconds (each holds an unclosed string).
BIG = 150_000
SMALL = 'goal main/0\nmain() >> [ show_line("hello") ]\nachieve main()\n'


class _Published(dict):
    """``client.diagnostics``, also keeping every publication in the order received: (uri, how many)."""

    def __init__(self):
        super().__init__()
        self.history: list[tuple[str, int]] = []

    def __setitem__(self, uri, diagnostics):
        self.history.append((uri, len(diagnostics)))
        super().__setitem__(uri, diagnostics)


@pytest_lsp.fixture(scope="module", config=SERVER)
async def client(lsp_client: LanguageClient):
    lsp_client.diagnostics = _Published()
    await lsp_client.initialize_session(T.InitializeParams(capabilities=client_capabilities("visual-studio-code")))
    yield
    await lsp_client.shutdown_session()


def _open(client: LanguageClient, path, text: str) -> str:
    uri = path.resolve().as_uri()
    client.text_document_did_open(T.DidOpenTextDocumentParams(T.TextDocumentItem(
        uri=uri, language_id="pfa", version=1, text=text)))
    return uri


async def _published(client: LanguageClient, uri: str, timeout: float = 300.0) -> list:
    async with asyncio.timeout(timeout):  # a bound for a stuck server, not a timing assertion
        while uri not in client.diagnostics:
            await asyncio.sleep(0.02)
    return list(client.diagnostics[uri])


def _big() -> str:
    return "".join(f'x("unclosed {i}\n' for i in range(BIG))


async def test_a_hover_on_another_file_is_answered_while_a_big_file_is_checked(client: LanguageClient, tmp_path):
    small = _open(client, tmp_path / "small.pfa", SMALL)
    assert await _published(client, small) == []
    big = _open(client, tmp_path / "big.pfa", _big())
    found = await client.text_document_hover_async(T.HoverParams(T.TextDocumentIdentifier(small), T.Position(1, 14)))
    assert "built-in" in found.contents.value  # show_line, from the small file's check
    assert big not in client.diagnostics  # answered before the big file's check ended
    errors = await _published(client, big)
    assert len(errors) == 30 and errors[0].range.start.line == 0


async def test_a_check_superseded_by_a_newer_text_is_not_published(client: LanguageClient, tmp_path):
    uri = _open(client, tmp_path / "edited.pfa", _big())
    # The user fixes the file while its first text is being checked.
    client.text_document_did_change(T.DidChangeTextDocumentParams(
        T.VersionedTextDocumentIdentifier(uri=uri, version=2), [T.TextDocumentContentChangeWholeDocument(text=SMALL)]))
    assert await _published(client, uri) == []
    # A request on the file itself is answered from its newest check.
    found = await client.text_document_hover_async(T.HoverParams(T.TextDocumentIdentifier(uri), T.Position(1, 14)))
    assert "built-in" in found.contents.value
    assert [n for u, n in client.diagnostics.history if u == uri] == [0]  # the 30 errors of the first text: never
