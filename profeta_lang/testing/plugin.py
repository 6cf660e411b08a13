"""The pytest plugin (entry point ``profeta`` in ``pytest11``): the ``profeta`` fixture and two options.

* ``--profeta-update``: ``profeta.golden(...)`` rewrites golden files with
  this run's text instead of comparing (review the diff, then commit).
* ``--profeta-coverage``: at the end of the session, a table of every plan
  of every program the tests ran, with how often each was chosen.

A mistake in a test's script, a program that does not load, or a golden
mismatch fails the test with the diagnostic or the diff alone, without a
Python traceback into the plugin.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import pytest

from . import coverage as _coverage
from .asl import AslRun, run_asl
from .golden import GoldenMismatch, check_golden
from .run import LoadError, Run, run_program, watch
from .script import ScriptError

_WRITTEN = pytest.StashKey[list]()
_ASL = (".asl", ".mas2j")
_ASL_OPTIONS = {"until", "max_cycles", "wall_timeout", "virtual", "seed", "capture"}
_COVERAGE = pytest.StashKey[Any]()


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("profeta", "PROFETA robot programs")
    group.addoption("--profeta-update", action="store_true", default=False,
                    help="rewrite the golden files of profeta.golden() with this run's output instead of comparing")
    group.addoption("--profeta-coverage", action="store_true", default=False,
                    help="after the tests, list every plan of the programs run, with how often each ran")


def pytest_configure(config: pytest.Config) -> None:
    config.stash[_WRITTEN] = []
    if config.getoption("profeta_coverage", False):
        cov = _coverage.PlanCoverage(config.rootpath)
        config.stash[_COVERAGE] = (cov, _coverage.activate(cov))


def pytest_unconfigure(config: pytest.Config) -> None:
    saved = config.stash.get(_COVERAGE, None)
    if saved is not None:
        _coverage.activate(saved[1])


def pytest_terminal_summary(terminalreporter: Any, exitstatus: int, config: pytest.Config) -> None:
    written = config.stash.get(_WRITTEN, [])
    if written:
        terminalreporter.section("profeta: golden files written")
        for how, path in written:
            terminalreporter.write_line(f"{how}: {path}")
    saved = config.stash.get(_COVERAGE, None)
    if saved is not None:
        terminalreporter.section("profeta: plan coverage")
        for line in saved[0].table():
            terminalreporter.write_line(line)


class Profeta:
    """The ``profeta`` fixture: run programs, compare with golden files.

    Relative paths are looked up from the test file's folder first, then from
    the current directory and pytest's rootdir.
    """

    def __init__(self, request: pytest.FixtureRequest):
        self._request = request
        self.update = bool(request.config.getoption("profeta_update", False))
        """True under ``--profeta-update``."""

    def path(self, name: str | Path) -> Path:
        """``name`` resolved: absolute, or the first that exists under the test's folder, cwd, rootdir."""
        p = Path(name)
        if p.is_absolute():
            return p
        for base in (self._request.path.parent, Path.cwd(), self._request.config.rootpath):
            if (base / p).exists():
                return base / p
        return self._request.path.parent / p

    def run(self, program: Any, **options: Any) -> Any:
        """Run ``program`` and return what happened.

        A ``.pfa`` path or an ``ir.Program``: :func:`~profeta_lang.testing.run_program`, a
        :class:`~profeta_lang.testing.Run`. An ``.asl`` agent, a ``.mas2j`` project or a list of
        ``.asl`` paths: :func:`~profeta_lang.testing.run_asl`, an :class:`~profeta_lang.testing.AslRun`.
        A path is resolved by :meth:`path`. A program that does not load, or a bad script, fails
        the test with its diagnostics.
        """
        if isinstance(program, (list, tuple)):
            return self._asl([self._found(p) for p in program], options)
        if isinstance(program, (str, Path)):
            program = self._found(program)
            if Path(program).suffix in _ASL:
                return self._asl([program], options)
        try:
            return run_program(program, **options)
        except (LoadError, ScriptError) as exc:
            problem = str(exc)
        pytest.fail(problem, pytrace=False)  # outside the except: the report is the diagnostic alone

    def _found(self, program: str | Path) -> str:
        found = self.path(program)
        if not found.exists():
            bases = dict.fromkeys(str(b) for b in (self._request.path.parent, Path.cwd(), self._request.config.rootpath))
            pytest.fail(f"no such file: {program} (looked in {', '.join(bases)})", pytrace=False)
        return str(found)

    def _asl(self, paths: list[str], options: dict) -> AslRun:
        wrong = sorted(set(options) - _ASL_OPTIONS)
        if wrong:
            pytest.fail(f"{', '.join(wrong)}: not an option of an .asl run (it takes {', '.join(sorted(_ASL_OPTIONS))})",
                        pytrace=False)
        try:
            return run_asl(paths, **options)
        except LoadError as exc:
            problem = str(exc)
        pytest.fail(problem, pytrace=False)

    def watch(self, engine: Any, **options: Any) -> Run:
        """:func:`~profeta_lang.testing.watch`: observe an engine built by the test."""
        return watch(engine, **options)

    def golden(self, name: str | Path, text: str) -> None:
        """Assert that ``text`` equals the golden file ``name`` (relative to the test file's folder).

        Under ``--profeta-update`` the file is written instead. A mismatch
        fails the test with a unified diff.
        """
        p = Path(name)
        path = p if p.is_absolute() else self._request.path.parent / p
        shown = os.path.relpath(path)
        if not shown.startswith(".."):
            path = Path(shown)  # as pytest names files: from the current directory
        try:
            how = check_golden(path, text, update=self.update)
        except GoldenMismatch as exc:
            mismatch = str(exc)
        else:
            mismatch = None
        if mismatch is not None:
            pytest.fail(mismatch, pytrace=False)  # outside the except: the report is the diff alone
        if how:
            self._request.config.stash[_WRITTEN].append((how, str(path)))


@pytest.fixture
def profeta(request: pytest.FixtureRequest) -> Profeta:
    """Run robot programs (``.pfa``, ``.asl``, ``.mas2j``) on virtual time and check them: ``profeta.run(...)``, ``profeta.golden(...)``."""
    return Profeta(request)
