"""The inspector on a recording: :func:`inspect_recording` replays a ``--record`` file and serves every cycle of it.

The program is built as ``profeta run --replay`` builds it (cli/run.py:
:func:`~profeta_lang.launch.build.build_engine` on a virtual clock, then
:func:`~profeta_lang.replay.prepare_replay`), watched with an unbounded
timeline, and replayed to the recording's end (:func:`~profeta_lang.replay.replay`:
virtual time, so at once). The :class:`~profeta_lang.inspect.control.Inspector`
returned is in mode ``"recording"``: paused, every cycle from 1 on its
timeline, nothing left to run (step, resume and commands are refused).
"""

from __future__ import annotations

from typing import Any, Callable

from ..core.errors import Diagnostic, Severity
from ..core.report import render
from ..replay import ReplayError, load_recording, prepare_replay, replay
from .control import Inspector

__all__ = ["inspect_recording"]


def inspect_recording(recording_path: str, program_path: str, *, sensors: bool = True, name: str | None = None,
                      reporter: Callable[[Diagnostic], None] | None = None) -> Inspector:
    """Replay ``recording_path`` with the program ``program_path``; an :class:`Inspector` over the whole run.

    Args:
        sensors: build the program's sensors (muted, as ``--replay`` does; False: ``--no-sensors``).
        name: the agent's name (default: the program's ``option name``, else its file's stem).
        reporter: receives the replay's diagnostics (default: none printed; the inspector lists them).

    Raises :class:`~profeta_lang.replay.ReplayError` (its ``message`` one plain
    sentence) when the recording cannot be read or the program does not compile.
    """
    from pathlib import Path

    from ..launch.build import build_engine
    from ..pfa import compile_file

    recording = load_recording(recording_path)
    if not Path(program_path).is_file():
        raise ReplayError(f"no such file: {program_path}")
    result = compile_file(program_path)
    if result.program is None:
        errors = [render(d) for d in result.diagnostics if d.severity is Severity.ERROR]
        raise ReplayError(f"{program_path} not inspected: {len(errors)} error{'s' if len(errors) != 1 else ''}\n"
                          + "\n".join(errors))
    program = result.program
    agent = name or str(program.options.get("name") or Path(program_path).stem)
    engine: Any = build_engine(program, virtual=True, reporter=reporter or (lambda d: None), load=False,
                               name=agent, default=False)
    prepare_replay(engine, program, recording, sensors=sensors)
    inspector = Inspector(engine, programs={agent: program_path}, buffer=None, paused=True, mode="recording")
    try:
        halted = replay(engine, recording)
    finally:
        engine.shutdown()
    inspector._ended = "halted" if halted else (recording.outcome or "ended")
    inspector.recording = {"path": recording_path, "last_cycle": recording.last_cycle,
                           "truncated": recording.truncated, "warnings": list(recording.warnings)}
    inspector.start()
    return inspector
