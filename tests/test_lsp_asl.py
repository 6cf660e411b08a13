"""`profeta lsp` on Jason's `.asl` files, end to end: hover, completion, definition, symbols, references, rename.

A real client (pytest-lsp) talks to the server in a subprocess over stdio,
as in tests/test_lsp.py. Needs the `lsp` extra; skipped without it, except
in CI (CI=true), where it must run.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

if os.environ.get("CI") != "true":
    pytest.importorskip("pygls")
    pytest.importorskip("pytest_lsp")

import pytest_lsp  # noqa: E402
from lsprotocol import types as T  # noqa: E402
from pytest_lsp import ClientServerConfig, LanguageClient, client_capabilities  # noqa: E402
from test_lsp import _change, _diagnostics, _doc, _pos, _versions  # noqa: E402  (the .pfa tests' helpers)

ROOT = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.asyncio(loop_scope="module")

SERVER = ClientServerConfig(server_command=[sys.executable, "-m", "profeta_lang.lsp"])


@pytest_lsp.fixture(scope="module", config=SERVER)
async def client(lsp_client: LanguageClient):
    await lsp_client.initialize_session(T.InitializeParams(
        capabilities=client_capabilities("visual-studio-code"), root_uri=ROOT.as_uri()))
    yield
    await lsp_client.shutdown_session()



def _open(client: LanguageClient, path: Path, text: str) -> str:
    uri = path.resolve().as_uri()
    client.diagnostics.pop(uri, None)
    _versions[uri] = 1
    client.text_document_did_open(T.DidOpenTextDocumentParams(T.TextDocumentItem(
        uri=uri, language_id="jason", version=1, text=text)))
    return uri


LIB = 'limit(3).\n+!report(N) <- .print("at ", N).\n'
AGENT = (
    "// a counting agent\n"
    '{ include("lib.asl") }\n'
    "count(0).\n"
    "big(X) :- count(X) & limit(L) & X > L.\n"
    "!start.\n"
    '@tick[atomic] +!start : count(N) & not big(N) <- .print("n ", N); -+count(N+1); !report(N); !!start.\n'
    "+!start <- .my_name(Me); !report(Me).\n"
    "-!start <- .fail.\n"
    "+count(X) : big(X) <- ?limit(Y); .findall(Z, count(Z), L); .print(Y, L).\n"
)


@pytest.fixture
def agent(tmp_path):
    (tmp_path / "lib.asl").write_text(LIB, encoding="utf-8")
    path = tmp_path / "agent.asl"
    path.write_text(AGENT, encoding="utf-8")
    return path, AGENT


async def _hover(client: LanguageClient, uri: str, text: str, needle: str, offset: int = 1) -> str | None:
    found = await client.text_document_hover_async(T.HoverParams(_doc(uri), _pos(text, needle, offset)))
    return None if found is None else found.contents.value


async def test_hover_on_an_internal_action_shows_its_call_and_doc(client: LanguageClient, agent):
    path, text = agent
    uri = _open(client, path, text)
    shown = await _hover(client, uri, text, ".findall")
    assert ".findall(T, Query, L)" in shown and "internal action" in shown and "each solution of Query" in shown
    shown = await _hover(client, uri, text, ".my_name")
    assert ".my_name(N)" in shown and "this agent's name" in shown
    assert await _hover(client, uri, text, "// a counting", 4) is None  # a comment is no name


async def test_hover_on_a_goal_lists_its_plans_and_where_it_is_posted(client: LanguageClient, agent):
    path, text = agent
    uri = _open(client, path, text)
    shown = await _hover(client, uri, text, "!report(N)", 2)
    assert "!report/1" in shown and "`+!report(N)` (lib.asl:2)" in shown
    assert "posted at:\n* line 6\n* line 7" in shown
    shown = await _hover(client, uri, text, "!!start", 3)
    assert "`@tick` `+!start` (line 6)" in shown and "`+!start` (line 7)" in shown
    assert "on failure (`-!`):\n* `-!start` (line 8)" in shown and "initial goal (line 5)" in shown


async def test_hover_on_a_belief_and_a_variable(client: LanguageClient, agent):
    path, text = agent
    uri = _open(client, path, text)
    shown = await _hover(client, uri, text, "count(N)")  # in a plan's context
    assert "count/1" in shown and "`count(0)` (line 3)" in shown and "`+count(X)` (line 9)" in shown
    assert "added or removed at:\n* line 6" in shown
    shown = await _hover(client, uri, text, "big(N)")
    assert "rules:\n* `big(X) :- " in shown and "(line 4)" in shown
    shown = await _hover(client, uri, text, "N); -+")
    assert "*variable*" in shown and "in the plan `+!start` (line 6), 5 occurrences" in shown


async def test_definition_of_a_goal_a_belief_an_include_and_a_test(client: LanguageClient, agent, tmp_path):
    path, text = agent
    uri = _open(client, path, text)
    lib_uri = (tmp_path / "lib.asl").resolve().as_uri()

    async def where(needle: str, offset: int = 1) -> list[tuple[str, int]]:
        found = await client.text_document_definition_async(T.DefinitionParams(_doc(uri), _pos(text, needle, offset)))
        return [(loc.uri, loc.range.start.line) for loc in found or []]

    assert await where("!report(N)", 2) == [(lib_uri, 1)]
    assert await where("!!start", 3) == [(uri, 5), (uri, 6), (uri, 7)]  # the +!start plans, then -!start
    assert await where("big(N)") == [(uri, 3)]  # the rule
    assert await where("count(N)") == [(uri, 2)]  # the initial belief
    assert await where('"lib.asl"', 2) == [(lib_uri, 0)]
    assert await where("?limit", 2) == [(lib_uri, 0)]


async def test_document_symbols_are_the_clauses_in_order(client: LanguageClient, agent):
    path, text = agent
    uri = _open(client, path, text)
    symbols = await client.text_document_document_symbol_async(T.DocumentSymbolParams(_doc(uri)))
    assert [(s.name, s.detail) for s in symbols] == [
        ("lib.asl", "include"), ("count(0)", "initial belief"), ("big(X) :- (count(X) & (limit(L) & (X > L)))", "rule"),
        ("!start", "initial goal"), ("+!start", "@tick"), ("+!start", "plan"), ("-!start", "plan"), ("+count(X)", "plan"),
    ]
    assert [s.kind for s in symbols[:5]] == [T.SymbolKind.Module, T.SymbolKind.Constant, T.SymbolKind.Function,
                                            T.SymbolKind.Event, T.SymbolKind.Method]
    assert symbols[4].range.start == T.Position(5, 0)


async def test_completion_after_a_dot_a_bang_and_a_plus(client: LanguageClient, agent):
    path, text = agent
    typing = text + "+!other <- .pri"
    uri = _open(client, path, typing)
    end = _pos(typing, ".pri", 4)
    found = await client.text_document_completion_async(T.CompletionParams(_doc(uri), end))
    items = {i.label: i for i in found.items}
    assert {"print", "println", "findall", "send", "length", "my_name"} <= set(items)
    assert items["print"].text_edit.range == T.Range(_pos(typing, ".pri", 1), end)
    assert items["length"].detail.startswith(".length(") and "argument" in items["length"].detail

    typing = text + "+!other <- !"
    _change(client, uri, typing)
    found = await client.text_document_completion_async(T.CompletionParams(_doc(uri), _pos(typing, "<- !", 4)))
    assert {(i.label, i.detail) for i in found.items} == {
        ("report", "goal report/1: 1 plan"), ("start", "goal start/0: 3 plans"),
        ("other", "goal other/0: 1 plan"),  # the plan being typed (it does not parse yet: made from its names)
    }
    typing = text + "+!other <- -+co"
    _change(client, uri, typing)
    found = await client.text_document_completion_async(T.CompletionParams(_doc(uri), _pos(typing, "<- -+co", 7)))
    assert {i.label for i in found.items} == {"big", "count", "limit"}  # not `co`, the name being typed


async def test_a_text_that_does_not_parse_keeps_its_other_clauses(client: LanguageClient, agent):
    path, text = agent
    broken = text.replace("-!start <- .fail.", "-!start <- .fail(")  # the clause being typed
    uri = _open(client, path, broken)
    assert [d for d in await _diagnostics(client, uri) if d.severity == T.DiagnosticSeverity.Error]
    symbols = await client.text_document_document_symbol_async(T.DocumentSymbolParams(_doc(uri)))
    names = [s.name for s in symbols]
    assert names[:6] == ["lib.asl", "count(0)", "big(X) :- (count(X) & (limit(L) & (X > L)))", "!start", "+!start", "+!start"]
    assert names[6:] == ["-!start"]  # the clause being typed, made from its names (it runs to the end of the text)
    shown = await _hover(client, uri, broken, "!report(N)", 2)
    assert "`+!report(N)` (lib.asl:2)" in shown


async def test_references_and_rename_of_a_goal_and_a_variable(client: LanguageClient, agent, tmp_path):
    path, text = agent
    uri = _open(client, path, text)
    lib_uri = (tmp_path / "lib.asl").resolve().as_uri()
    found = await client.text_document_references_async(T.ReferenceParams(
        context=T.ReferenceContext(include_declaration=True), text_document=_doc(uri),
        position=_pos(text, "!report(N)", 2)))
    assert sorted((r.uri == lib_uri, r.range.start.line) for r in found) == [(False, 5), (False, 6), (True, 1)]
    edit = await client.text_document_rename_async(T.RenameParams(_doc(uri), _pos(text, "!report(N)", 2), "tell"))
    assert sorted(len(edits) for edits in edit.changes.values()) == [1, 2]
    edit = await client.text_document_rename_async(T.RenameParams(_doc(uri), _pos(text, "N); -+", 0), "Count"))
    assert [(e.range.start.line, e.new_text) for e in edit.changes[uri]] == [(5, "Count")] * 5
    refused = await client.text_document_rename_async(T.RenameParams(_doc(uri), _pos(text, ".print", 1), "say"))
    assert refused is None  # an internal action is not the program's to rename


async def test_columns_are_utf16_after_non_ascii_text_and_an_open_include_counts(client: LanguageClient, tmp_path):
    (tmp_path / "inc.asl").write_text("+!other <- true.\n", encoding="utf-8")
    text = '{ include("inc.asl") }\n+!go <- .print("é😀"); !greet.\n'
    uri = _open(client, tmp_path / "main.asl", text)
    inc_text = "// unsaved: the plan moved down a line\n\n+!greet <- .print(hi).\n"
    inc_uri = _open(client, tmp_path / "inc.asl", inc_text)
    found = await client.text_document_definition_async(T.DefinitionParams(_doc(uri), _pos(text, "!greet", 2)))
    assert [(loc.uri, loc.range.start.line) for loc in found] == [(inc_uri, 2)]
    shown = await _hover(client, uri, text, "!greet", 2)
    assert "`+!greet` (inc.asl:3)" in shown


async def test_a_pfa_file_offers_nothing_after_an_asl_trigger_character(client: LanguageClient, tmp_path):
    text = "belief seen/1\n+seen(\"X\") >> [ show(\"X\") ]\n"
    uri = _open(client, tmp_path / "plain.pfa", text)
    at = _pos(text, "show", 0)
    found = await client.text_document_completion_async(T.CompletionParams(
        _doc(uri), at, T.CompletionContext(T.CompletionTriggerKind.TriggerCharacter, trigger_character="!")))
    assert list(found.items) == []
    found = await client.text_document_completion_async(T.CompletionParams(_doc(uri), at))
    assert "seen" in {i.label for i in found.items}  # asked otherwise, .pfa's own completion answers


async def test_an_included_file_sees_the_goals_its_open_includer_posts(client: LanguageClient, agent, tmp_path):
    path, text = agent
    lib_uri = _open(client, tmp_path / "lib.asl", LIB)
    _open(client, path, text)
    shown = await _hover(client, lib_uri, LIB, "+!report", 3)
    assert "`+!report(N)` (line 2)" in shown and "posted at:\n* agent.asl:6\n* agent.asl:7" in shown
    found = await client.text_document_definition_async(T.DefinitionParams(_doc(lib_uri), _pos(LIB, "limit", 1)))
    assert [loc.range.start.line for loc in found] == [0]


async def test_the_token_scan_gives_each_name_its_role():
    from profeta_lang.lsp.asl_scan import scan

    text = (
        '{ include("f.asl") }\n~p(c).\nq(X) :- ~p(X) & r.\n!go.\n@[atomic] +~p(X) : q(X) <- -+r; ?q(Y); .print(Y).\n'
        "@l1 -!go(N) <- !!go(N+1); .add_plan({ +!h <- x }); +s.\n+!broken <- foo(\n"
    )
    found = scan(text, "t.asl")
    roles = [(o.role, o.name, o.arity, o.kind, o.op) for o in found.occs if o.role != "var"]
    assert roles == [
        ("include", "f.asl", None, "", ""), ("fact", "p", 1, "", ""), ("literal", "c", 0, "", ""),
        ("head", "q", 1, "", ""), ("literal", "p", 1, "", ""), ("literal", "r", 0, "", ""),
        ("initial", "go", 0, "", ""),
        ("literal", "atomic", 0, "", ""), ("trigger", "p", 1, "belief", "+"), ("literal", "q", 1, "", ""),
        ("belief", "r", 0, "", ""), ("test", "q", 1, "", ""), ("internal", ".print", 1, "", ""),
        ("label", "l1", None, "", ""), ("trigger", "go", 1, "achieve", "-"), ("goal", "go", 1, "", ""),
        ("internal", ".add_plan", 1, "", ""), ("goal", "h", 0, "", ""), ("literal", "x", 0, "", ""),
        ("belief", "s", 0, "", ""),
        ("trigger", "broken", 0, "achieve", "+"), ("literal", "foo", None, "", ""),  # its parenthesis never closes
    ]
    assert len(found.clauses) == 7  # the directive, six clauses ended by `.`, and the one being typed
    assert found.at(5, 20).name == "q" and found.at(5, 21).name == "q"  # `: q(X)`: on the name and just after it
