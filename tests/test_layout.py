"""The package's layout (docs/architecture.md): the layers hold, every name the docs show imports, old names still do.

* the import contracts in ``pyproject.toml`` (layers from the tools down to
  the core, the engine free of front ends and middleware, no import circles)
  are kept, as ``lint-imports`` in ``.ci/run`` also checks;
* every ``profeta_lang...`` name that ``docs/`` and the READMEs show imports,
  and so does every name they showed before the layout in layers;
* an old module name is the very module at its new place (one object), or,
  for a module that was split, a view of its parts;
* nothing inside the package uses an old name, and no module is too long to
  read in one sitting.
"""

from __future__ import annotations

import ast
import importlib
import os
import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import pytest

import profeta_lang
from profeta_lang._moved import MOVED

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "profeta_lang"
DOCS = sorted((ROOT / "docs").glob("*.md")) + [ROOT / "README.md", ROOT / "programs" / "README.md", ROOT / "bench" / "README.md"]

# What the docs showed before the layout in layers (profeta_lang 0.1.0 as of issue 22):
# each must go on working, as a module or as a name in one.
SHOWN_BEFORE = [
    "profeta_lang.Action", "profeta_lang.Engine", "profeta_lang.Reactor", "profeta_lang.Sensor",
    "profeta_lang.SingletonBelief", "profeta_lang.VirtualClock", "profeta_lang.ir", "profeta_lang.PROFETA",
    "profeta_lang.clock.RealClock", "profeta_lang.clock.VirtualClock", "profeta_lang.engine.Engine",
    "profeta_lang.engine.RunResult", "profeta_lang.gcpause.gc_paused", "profeta_lang.launch.build_engine",
    "profeta_lang.launch.run_limits", "profeta_lang.pfa.compile_file", "profeta_lang.pfa.load_program",
    "profeta_lang.ros2.RosAction", "profeta_lang.ros2.RosBridge", "profeta_lang.system.System",
    "profeta_lang.testing.action", "profeta_lang.testing.at", "profeta_lang.testing.belief",
    "profeta_lang.testing.fail_action", "profeta_lang.testing.failure", "profeta_lang.testing.halted",
    "profeta_lang.testing.plan", "profeta_lang.testing.raise_in_sensor", "profeta_lang.testing.stage",
    "profeta_lang.testing.state", "profeta_lang.testing.run_program", "profeta_lang.builtins",
    "profeta_lang.codegen", "profeta_lang.codegen.cache_info", "profeta_lang.entities.Sensor",
    "profeta_lang.entities.AsyncSensor", "profeta_lang.kb.canonical", "profeta_lang.pfa.tables",
    "profeta_lang.pyexec.guard_from_source", "profeta_lang.pyexec.statement_from_source", "profeta_lang.replay",
    "profeta_lang.replay.Recorder", "profeta_lang.replay.replay", "profeta_lang.trace.TraceEvent",
    "profeta_lang.tracefmt", "profeta_lang.tracefmt.TRACE_FORMAT_VERSION", "profeta_lang.tracefmt.TextTrace",
    "profeta_lang.tracefmt.JsonTrace", "profeta_lang.runtime.Event", "profeta_lang.cli.main",
    "profeta_lang.repl.Session", "profeta_lang.launch.uses_virtual_time",
]

# The paper's API: what `from profeta_lang import *` must give (README, docs/language.md).
PAPER_API = {
    "Belief", "SingletonBelief", "Reactor", "Goal", "Action", "AsyncAction", "Sensor", "AsyncSensor", "PROFETA",
    "Engine", "RunResult", "RealClock", "VirtualClock", "stage", "set_stage", "defining", "PlanCollector", "start",
    "show", "show_line", "halt", "fail", "nop", "wait_seconds", "after", "every", "cancel_timer", "action_failed",
    "sensor_failing", "send", "broadcast", "peer", "source", "Rule", "rule",
}


#: The packages of optional extras (the inspector's server imports them at its top).
OPTIONAL = {"starlette", "uvicorn"}


def resolve(dotted: str) -> object:
    """The object a dotted name stands for: the longest prefix that imports as a module, then attributes."""
    parts = dotted.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj: object = importlib.import_module(".".join(parts[:cut]))
        except ModuleNotFoundError as exc:
            if exc.name in OPTIONAL:  # the module is there, an extra it needs is not
                raise
            continue
        for attr in parts[cut:]:
            obj = getattr(obj, attr)
        return obj
    raise ModuleNotFoundError(dotted)


def documented_names() -> set[str]:
    """``profeta_lang...`` names the docs show: dotted references, and ``from profeta_lang... import a, b`` lines."""
    names: set[str] = set()
    for path in DOCS:
        text = path.read_text(encoding="utf-8")
        for m in re.finditer(r"from (profeta_lang[\w.]*) import (\([^)]*\)|[^\n#]+)", text):
            for item in m.group(2).strip("()").split(","):
                name = item.split(" as ")[0].strip()
                if name.isidentifier():
                    names.add(f"{m.group(1)}.{name}")
        names.update(m.group(1).rstrip(".") for m in re.finditer(r"(?<![\w/])(profeta_lang(?:\.[A-Za-z_]\w*)+)", text))
    return names


@pytest.mark.parametrize("name", sorted(documented_names()))
def test_every_name_the_docs_show_imports(name: str) -> None:
    try:
        resolve(name)
    except ModuleNotFoundError as exc:  # a module of an optional extra that is not installed (its docs say which)
        if exc.name not in OPTIONAL or os.environ.get("CI") == "true":
            raise
        pytest.skip(f"{name} needs {exc.name}, an optional extra's package")


@pytest.mark.parametrize("name", SHOWN_BEFORE)
def test_every_name_the_docs_showed_before_the_layout_still_imports(name: str) -> None:
    resolve(name)


def test_the_papers_api_is_what_a_star_import_gives() -> None:
    namespace: dict = {}
    exec("from profeta_lang import *", namespace)
    assert PAPER_API <= set(namespace)
    assert namespace["Engine"] is resolve("profeta_lang.engine.machine.Engine")


@pytest.mark.parametrize("old", sorted(MOVED))
def test_an_old_module_name_is_the_module_at_its_new_place(old: str) -> None:
    module = importlib.import_module(old)
    new = MOVED[old]
    if isinstance(new, str):
        assert module is importlib.import_module(new)
        assert module.__name__ == new and module.__spec__.name == new  # its own name kept: pickles, reloads
    else:  # a module that was split: a view whose names are its parts'
        for part in map(importlib.import_module, new):
            for name in getattr(part, "__all__", ()):
                assert getattr(module, name) is getattr(part, name)


def test_an_old_name_also_reads_as_an_attribute_of_its_package() -> None:
    assert profeta_lang.clock is importlib.import_module("profeta_lang.core.clock")
    with pytest.raises(AttributeError):
        profeta_lang.no_such_module  # noqa: B018


def test_an_old_name_runs_with_python_minus_m() -> None:
    # `python -m profeta_lang.pfa.tables` (docs/language.md) runs the code of the module at its new place:
    # runpy asks for the old name's spec and code in a fresh interpreter (running it would write the tables).
    probe = ("import importlib.util; spec = importlib.util.find_spec('profeta_lang.pfa.tables'); "
             "code = spec.loader.get_code('profeta_lang.pfa.tables'); print(spec.origin); print(code.co_filename)")
    done = subprocess.run([sys.executable, "-c", probe], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    origin, filename = done.stdout.split()
    assert origin == filename == str(PACKAGE / "pfa" / "syntax" / "tables.py")


def _imported_modules(path: Path) -> set[str]:
    """Every module ``path`` imports (top level or inside a function), as absolute names."""
    package = list(path.relative_to(ROOT).parts[:-1])  # a module's package (an __init__.py's: its own)
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = package[: len(package) - node.level + 1] if node.level else []
            module = ".".join(base + ([node.module] if node.module else []))
            found.add(module)
            found.update(f"{module}.{a.name}" for a in node.names)
    return found


def test_nothing_in_the_package_uses_an_old_module_name() -> None:
    for path in PACKAGE.rglob("*.py"):
        if path.name == "_moved.py":
            continue
        used = _imported_modules(path) & set(MOVED)
        assert not used, f"{path.relative_to(ROOT)} imports {sorted(used)}: import the module at its new place"


# Generated tables are not read by people; everything else is kept short enough to read in one sitting.
MAX_LINES = 500


def test_no_module_is_longer_than_a_sitting() -> None:
    long = {str(p.relative_to(ROOT)): n for p in sorted(PACKAGE.rglob("*.py"))
            if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_LINES}
    assert not long, f"split these modules (at most {MAX_LINES} lines each, docs/architecture.md): {long}"


def test_the_import_contracts_hold() -> None:
    done = subprocess.run(
        [sys.executable, "-c", "import sys; from importlinter.cli import lint_imports_command; "
         "sys.exit(lint_imports_command())", "--no-cache"],
        cwd=ROOT, capture_output=True, text=True, timeout=300,
    )
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-2000:]
