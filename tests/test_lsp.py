"""`profeta lsp` end to end: a real client (pytest-lsp) talks to the server in a subprocess over stdio.

Needs the `lsp` extra; skipped without it, except in CI (CI=true), where it must run.
"""

from __future__ import annotations

import asyncio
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

from profeta_lang.lsp.outline import TOKEN_TYPES  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
FORKLIFT = ROOT / "programs" / "forklift.pfa"
pytestmark = pytest.mark.asyncio(loop_scope="module")


SERVER = ClientServerConfig(server_command=[sys.executable, "-m", "profeta_lang.lsp"])


async def _session(lsp_client: LanguageClient, editor: str, options: dict | None = None):
    """Initialize a session as ``editor`` would, run the tests, shut it down."""
    await lsp_client.initialize_session(T.InitializeParams(
        capabilities=client_capabilities(editor), root_uri=ROOT.as_uri(), initialization_options=options))
    yield
    await lsp_client.shutdown_session()


@pytest_lsp.fixture(scope="module", config=SERVER)
async def client(lsp_client: LanguageClient):
    async for _ in _session(lsp_client, "visual-studio-code"):
        yield


# ---------------------------------------------------------------- helpers

_versions: dict[str, int] = {}


def _open(client: LanguageClient, path: Path, text: str | None = None) -> str:
    uri = path.resolve().as_uri()
    client.diagnostics.pop(uri, None)
    _versions[uri] = 1
    client.text_document_did_open(T.DidOpenTextDocumentParams(T.TextDocumentItem(
        uri=uri, language_id="pfa", version=1, text=path.read_text(encoding="utf-8") if text is None else text,
    )))
    return uri


def _change(client: LanguageClient, uri: str, text: str) -> None:
    _versions[uri] += 1
    client.diagnostics.pop(uri, None)
    client.text_document_did_change(T.DidChangeTextDocumentParams(
        T.VersionedTextDocumentIdentifier(uri=uri, version=_versions[uri]),
        [T.TextDocumentContentChangeWholeDocument(text=text)],
    ))


async def _diagnostics(client: LanguageClient, uri: str, timeout: float = 30.0) -> list[T.Diagnostic]:
    """The next diagnostics published for ``uri`` (the tests clear the last ones first)."""
    async with asyncio.timeout(timeout):
        while uri not in client.diagnostics:
            await asyncio.sleep(0.02)
    return list(client.diagnostics[uri])


def _pos(text: str, needle: str, offset: int = 0) -> T.Position:
    """The UTF-16 position of the first ``needle`` in ``text`` (plus ``offset`` characters)."""
    index = text.index(needle) + offset
    line = text.count("\n", 0, index)
    start = text.rfind("\n", 0, index) + 1
    return T.Position(line, len(text[start:index].encode("utf-16-le")) // 2)


def _doc(uri: str) -> T.TextDocumentIdentifier:
    return T.TextDocumentIdentifier(uri=uri)


ROBOT = '''from profeta_lang import Action, Belief

class beep(Action):
    """Sound the buzzer `n` times."""
    def __init__(self, n, loud=False):
        super().__init__(n)
    def execute(self):
        pass
'''


@pytest.fixture
def program(tmp_path):
    (tmp_path / "robot.py").write_text(ROBOT, encoding="utf-8")
    (tmp_path / "lib.pfa").write_text("belief seen/1\n", encoding="utf-8")
    text = (
        'import robot\ninclude "lib.pfa"\ngoal main/0\n\n'
        'main() >> [ set_stage("busy") ]\n'
        'stage("busy")\n'
        '+seen("X") / (lambda: X > 1) >> [ beep("X"), show_line("X") ]\n'
        '-seen("X") >> [ set_stage("busy") ]\n'
        "achieve main()\n"
    )
    path = tmp_path / "main.pfa"
    path.write_text(text, encoding="utf-8")
    return path, text


# ---------------------------------------------------------------- diagnostics


async def test_an_error_is_published_at_its_range_and_cleared_when_fixed(client: LanguageClient, tmp_path):
    text = "belief pallet/2\n+palet(\"X\", \"Y\") >> [ show(\"X\") ]\n"
    uri = _open(client, tmp_path / "bad.pfa", text)
    found = await _diagnostics(client, uri)
    errors = [d for d in found if d.severity == T.DiagnosticSeverity.Error]
    assert [(e.range.start.line, e.range.start.character, e.range.end.character) for e in errors] == [(1, 1, 6)]
    assert "palet" in errors[0].message and errors[0].source == "profeta"
    assert any("did you mean `pallet`" in r.message for r in errors[0].related_information)
    _change(client, uri, text.replace("+palet(", "+pallet("))
    found = await _diagnostics(client, uri)
    assert [d for d in found if d.severity == T.DiagnosticSeverity.Error] == []


async def test_an_asl_file_gets_its_jason_diagnostics_and_hover_finds_nothing(client: LanguageClient, tmp_path):
    text = "!go.\n+!go <- .prnt(hello).\n"
    uri = _open(client, tmp_path / "agent.asl", text)
    found = await _diagnostics(client, uri)
    assert [(d.range.start.line, d.message) for d in found] == [(1, "unknown internal action .prnt")]
    assert await client.text_document_hover_async(T.HoverParams(_doc(uri), _pos(text, "prnt"))) is None
    _change(client, uri, text.replace(".prnt", ".print"))
    assert await _diagnostics(client, uri) == []


async def test_an_error_in_an_included_file_shows_there_and_at_the_include(client: LanguageClient, tmp_path):
    (tmp_path / "lib2.pfa").write_text("belief ok/0\n+ok() >> [ nosuch() ]\n", encoding="utf-8")
    text = 'include "lib2.pfa"\n+ok() >> [ show(1) ]\n'
    uri = _open(client, tmp_path / "root.pfa", text)
    lib_uri = (tmp_path / "lib2.pfa").resolve().as_uri()
    at_include = [d for d in await _diagnostics(client, uri) if d.severity == T.DiagnosticSeverity.Error]
    assert [d.range.start.line for d in at_include] == [0]
    assert "nosuch" in at_include[0].message
    in_lib = await _diagnostics(client, lib_uri)
    assert [(d.range.start.line, d.range.start.character) for d in in_lib if "nosuch" in d.message] == [(1, 11)]


async def test_a_fragment_is_checked_as_included_and_shows_only_its_own_findings(client: LanguageClient, tmp_path):
    # fleet_aisle.pfa uses names fleet_forklift.pfa declares or imports (granted, stop_robot, ...).
    uri = _open(client, ROOT / "programs" / "fleet_aisle.pfa")
    assert await _diagnostics(client, uri) == []
    assert any(m.message.endswith("fleet_aisle.pfa: checked as included by " + str(ROOT / "programs" / "fleet_forklift.pfa"))
               for m in client.log_messages)
    # A real mistake in a fragment: that one only, and none of the includer's own findings.
    (tmp_path / "main.pfa").write_text('reactor ping/1\ninclude "part.pfa"\nbelieve ping("a")\ngoal unused/0\n',
                                       encoding="utf-8")
    text = '+ping("X") / (lambda: X != "c") >> [ show_line("X") ]\n+ping("c") >> [ show_line(Y) ]\n'
    (tmp_path / "part.pfa").write_text(text, encoding="utf-8")
    uri = _open(client, tmp_path / "part.pfa")
    found = await _diagnostics(client, uri)
    assert [(d.range.start.line, d.range.start.character, d.message) for d in found] == [(1, 26, "unknown name `Y`")]
    _change(client, uri, text.replace("show_line(Y)", 'show_line("y")'))
    assert await _diagnostics(client, uri) == []
    assert (tmp_path / "main.pfa").resolve().as_uri() not in client.diagnostics  # its `unused` warning is not published


# ---------------------------------------------------------------- navigation


async def test_hover_tells_kind_arity_docstring_and_stage_plans(client: LanguageClient, program):
    path, text = program
    uri = _open(client, path)
    await _diagnostics(client, uri)

    async def hover(needle, offset=1):
        found = await client.text_document_hover_async(T.HoverParams(_doc(uri), _pos(text, needle, offset)))
        return found.contents.value if found else None

    belief = await hover('+seen(')
    assert "belief seen/1" in belief and "lib.pfa:1" in belief
    action = await hover("beep(")
    assert "Sound the buzzer" in action and "(n, loud=...)" in action and "robot.py:3" in action
    stage = await hover('stage("busy")', 8)
    assert "2 plans" in stage
    builtin = await hover("show_line")
    assert "built-in" in builtin


async def test_hover_on_wait_tells_its_three_forms(client: LanguageClient, tmp_path):
    text = 'goal main/0\nreactor go/0\nmain() >> [ wait(+go(), 30), wait(2.5) ]\nachieve main()\n'
    uri = _open(client, tmp_path / "waits.pfa", text)
    assert await _diagnostics(client, uri) == []
    found = await client.text_document_hover_async(T.HoverParams(_doc(uri), _pos(text, "wait(2.5)", 1)))
    assert "built-in" in found.contents.value and "R24" in found.contents.value


async def test_definition_goes_into_pfa_and_into_python(client: LanguageClient, program):
    path, text = program
    uri = _open(client, path)
    await _diagnostics(client, uri)
    into_pfa = await client.text_document_definition_async(T.DefinitionParams(_doc(uri), _pos(text, "+seen(", 2)))
    assert [(loc.uri.endswith("/lib.pfa"), loc.range.start.line, loc.range.start.character) for loc in into_pfa] == [
        (True, 0, 7)
    ]
    into_py = await client.text_document_definition_async(T.DefinitionParams(_doc(uri), _pos(text, "beep(", 1)))
    assert [(loc.uri.endswith("/robot.py"), loc.range.start.line) for loc in into_py] == [(True, 2)]
    stage = await client.text_document_definition_async(T.DefinitionParams(_doc(uri), _pos(text, 'set_stage("busy")', 12)))
    assert [loc.range.start.line for loc in stage] == [5]


async def test_references_of_a_stage_and_a_goal(client: LanguageClient, program):
    path, text = program
    uri = _open(client, path)
    await _diagnostics(client, uri)
    refs = await client.text_document_references_async(T.ReferenceParams(
        context=T.ReferenceContext(include_declaration=True), text_document=_doc(uri),
        position=_pos(text, 'stage("busy")', 8)))
    assert sorted(r.range.start.line for r in refs) == [4, 5, 7]
    refs = await client.text_document_references_async(T.ReferenceParams(
        context=T.ReferenceContext(include_declaration=False), text_document=_doc(uri), position=_pos(text, "main()", 1)))
    assert sorted(r.range.start.line for r in refs) == [4, 8]


async def test_rename_a_belief_across_an_include(client: LanguageClient, program):
    path, text = program
    uri = _open(client, path)
    await _diagnostics(client, uri)
    edit = await client.text_document_rename_async(T.RenameParams(_doc(uri), _pos(text, "+seen(", 2), "spotted"))
    changes = {Path(k).name: sorted((e.range.start.line, e.range.start.character, e.new_text) for e in v)
               for k, v in edit.changes.items()}
    assert changes == {
        "lib.pfa": [(0, 7, "spotted")],
        "main.pfa": [(6, 1, "spotted"), (7, 1, "spotted")],
    }
    refused = await client.text_document_rename_async(T.RenameParams(_doc(uri), _pos(text, "beep(", 1), "boop"))
    assert refused is None  # a Python class is renamed in Python


# ---------------------------------------------------------------- editing help


async def test_completion_offers_stages_inside_set_stage(client: LanguageClient, program):
    path, text = program
    uri = _open(client, path)
    await _diagnostics(client, uri)
    edited = text + '+seen("Q") >> [ set_stage("'
    _change(client, uri, edited)
    await _diagnostics(client, uri)
    lines = edited.split("\n")
    at = T.Position(len(lines) - 1, len(lines[-1]))
    found = await client.text_document_completion_async(T.CompletionParams(_doc(uri), at))
    assert [i.label for i in found.items] == ["busy"]
    # Inside another string of the plan: the variables bound before the cursor.
    edited = text + '+seen("Q") >> [ show("'
    _change(client, uri, edited)
    await _diagnostics(client, uri)
    lines = edited.split("\n")
    found = await client.text_document_completion_async(
        T.CompletionParams(_doc(uri), T.Position(len(lines) - 1, len(lines[-1]))))
    assert [i.label for i in found.items] == ["Q"]
    # At the start of a line: keywords and names with their arity.
    edited = text + "bel"
    _change(client, uri, edited)
    await _diagnostics(client, uri)
    found = await client.text_document_completion_async(
        T.CompletionParams(_doc(uri), T.Position(len(lines) - 1, 3)))
    labels = {i.label: i.detail for i in found.items}
    assert "belief" in labels and labels["seen"] == "belief seen/1" and labels["beep"] == "action beep/N"


async def test_semantic_tokens_of_the_forklift(client: LanguageClient):
    uri = _open(client, FORKLIFT)
    await _diagnostics(client, uri)
    found = await client.text_document_semantic_tokens_full_async(T.SemanticTokensParams(_doc(uri)))
    lines = FORKLIFT.read_text(encoding="utf-8").split("\n")
    tokens, line, start = {}, 0, 0
    data = found.data
    for i in range(0, len(data), 5):
        line += data[i]
        start = data[i + 1] if data[i] else start + data[i + 1]
        tokens[(line, start)] = (lines[line][start:start + data[i + 2]], TOKEN_TYPES[data[i + 3]])
    row = next(n for n, t in enumerate(lines) if t.startswith('+lift("P")'))
    assert tokens[(row, 1)] == ("lift", "event")
    assert tokens[(row, 6)] == ('"P"', "variable")
    assert tokens[(row, 13)][1] == "macro"  # the guard's Python
    stage_row = next(n for n, t in enumerate(lines) if t.startswith('stage("pick")'))
    assert tokens[(stage_row, 7)] == ("pick", "namespace")
    def_row = next(n for n, t in enumerate(lines) if t.startswith("def drive_and_avoid"))
    assert tokens[(def_row, 20)] == ("move_command", "parameter")
    assert ("stop_robot", "function") in tokens.values()


async def test_outline_and_formatting(client: LanguageClient, tmp_path):
    text = 'belief b/1\n+b("X")>>[show("X")]\nstage("s")\n+start() >> [ show(1) ]\n'
    uri = _open(client, tmp_path / "fmt.pfa", text)
    await _diagnostics(client, uri)
    symbols = await client.text_document_document_symbol_async(T.DocumentSymbolParams(_doc(uri)))
    assert [s.name for s in symbols] == ["+b/1", 'stage("s")']
    assert [c.name for c in symbols[1].children] == ["+start/0"]
    edits = await client.text_document_formatting_async(T.DocumentFormattingParams(
        _doc(uri), T.FormattingOptions(tab_size=4, insert_spaces=True)))
    assert len(edits) == 1 and '+b("X") >> [ show("X") ]' in edits[0].new_text


async def test_columns_are_utf16_after_non_ascii_text(client: LanguageClient, tmp_path):
    text = 'belief b/1\n+b("é😀") >> [ show("😀😀"), nosuch() ]\n'
    uri = _open(client, tmp_path / "utf16.pfa", text)
    found = [d for d in await _diagnostics(client, uri) if "nosuch" in d.message]
    # Before `nosuch` the line holds three emoji: each one character, but two UTF-16 code units.
    column = text.split("\n")[1].index("nosuch") + 3
    assert [(d.range.start.character, d.range.end.character) for d in found] == [(column, column + 6)]
    hover = await client.text_document_hover_async(T.HoverParams(_doc(uri), _pos(text, "show(", 2)))
    assert "built-in" in hover.contents.value


async def test_definition_of_a_group_a_constant_and_an_include(client: LanguageClient, tmp_path):
    (tmp_path / "part.pfa").write_text("belief p/0\n", encoding="utf-8")
    text = 'include "part.pfa"\nconst N = 3\ndef twice(x):\n    +p() >> [ show(x) ]\ntwice(N)\n'
    uri = _open(client, tmp_path / "defs.pfa", text)
    await _diagnostics(client, uri)

    async def where(needle, offset):
        found = await client.text_document_definition_async(T.DefinitionParams(_doc(uri), _pos(text, needle, offset)))
        return [(Path(loc.uri).name, loc.range.start.line, loc.range.start.character) for loc in found]

    assert await where("twice(N)", 1) == [("defs.pfa", 2, 4)]
    assert await where("twice(N)", 6) == [("defs.pfa", 1, 6)]
    assert await where('"part.pfa"', 2) == [("part.pfa", 0, 0)]


async def test_the_server_reads_modules_without_running_them(client: LanguageClient, tmp_path):
    (tmp_path / "noisy.py").write_text(
        "import pathlib\npathlib.Path(__file__).with_name('RAN').write_text('x')\n"
        "from profeta_lang import Action\nclass act(Action):\n    pass\n",
        encoding="utf-8",
    )
    text = "import noisy\ngoal g/0\ng() >> [ act() ]\nachieve g()\n"
    uri = _open(client, tmp_path / "quiet.pfa", text)
    assert await _diagnostics(client, uri) == []
    assert not (tmp_path / "RAN").exists()


@pytest_lsp.fixture(scope="module", config=SERVER)
async def importing_client(lsp_client: LanguageClient):
    async for _ in _session(lsp_client, "neovim", {"importModules": True}):
        yield


async def test_with_import_modules_set_the_modules_are_imported_and_reloaded_on_command(
        importing_client: LanguageClient, tmp_path):
    module = tmp_path / "counted.py"
    module.write_text(
        "import pathlib\np = pathlib.Path(__file__).with_name('RUNS')\np.write_text(p.read_text() + 'x' if p.exists() else 'x')\n"
        "from profeta_lang import Action\nclass one(Action):\n    pass\n",
        encoding="utf-8",
    )
    text = "import counted\ngoal g/0\ng() >> [ one() ]\nachieve g()\n"
    uri = _open(importing_client, tmp_path / "loud.pfa", text)
    assert await _diagnostics(importing_client, uri) == []
    assert (tmp_path / "RUNS").read_text() == "x"
    # Edit the module: a new action; the reload command imports it again.
    module.write_text(module.read_text().replace("class one", "class two"), encoding="utf-8")
    importing_client.diagnostics.pop(uri, None)
    await importing_client.workspace_execute_command_async(T.ExecuteCommandParams(command="profeta.reloadModules"))
    found = await _diagnostics(importing_client, uri)
    assert [d.message.split(":")[0] for d in found] == ["unknown name `one`"]
    assert (tmp_path / "RUNS").read_text() == "xx"
