"""Jason, the Java reference interpreter of AgentSpeak, as a third column of the benchmark.

Jason is not installed with the project: the bench measures it only when it is
given a jar (``python -m bench --jason-jar PATH`` or ``PROFETA_JASON_JAR``), which
must be Jason 3.3.0 built from its source and run with Java 21 or newer (bench/README.md).

Every measurement is a fresh ``java`` process running one of the peer programs
of ``peers/jason/`` (copied into a temporary directory with the workload's size
written in) under Jason's own runner, ``jason.infra.local.RunLocalMAS``, with
its console logging (the default opens a window) and no network services. The
wall time and the peak resident memory are the process's own (``wait4``). Each
program times its own work with ``.nano_time``, checks its outcome and prints
one ``RESULT key=value ...`` line, which is parsed and checked here, so a run
that did the wrong work fails instead of scoring.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path

PROGRAMS = Path(__file__).resolve().parent / "peers" / "jason"
ENV_VAR = "PROFETA_JASON_JAR"
RUNNER = "jason.infra.local.RunLocalMAS"
# Jason's own console logging configuration, read from inside the jar.
LOG_CONF = "$jasonJar/templates/console-info-logging.properties"
EXPECTED_VERSION = "3.3.0"
TIMEOUT_S = 600.0


class JasonError(Exception):
    """A Jason run that could not be made or did not do its work; the message says which."""


SIZE = object()  # in Program.expects: the field must equal the size the program ran at
ANY = object()  # in Program.expects: the field must be there


@dataclass(frozen=True)
class Program:
    """A peer program: its ``.mas2j``, the files it needs, where the size goes, what it must report."""

    mas2j: str
    sources: tuple[str, ...]
    # (file, pattern): the first match of ``pattern`` in ``file`` gets the size;
    # the pattern's one group is the number to replace.
    size_at: tuple[tuple[str, str], ...]
    # The RESULT fields that say the work was done, and their values.
    expects: dict[str, object]


def _events(name: str) -> Program:
    return Program(f"{name}.mas2j", (f"{name}.asl",), ((f"{name}.asl", r"\bevents\((\d+)\)"),), {"events": SIZE, "left": "0"})


PROGRAMS_BY_NAME = {
    "startup": Program("startup.mas2j", ("startup.asl",), (), {"version": ANY}),
    "w1": Program("counting.mas2j", ("counting.asl",), (("counting.asl", r"\bmax_count\((\d+)\)"),), {"count": SIZE}),
    "w2": Program(
        "counting_agents.mas2j",
        ("counting_agents.asl", "monitor.asl"),
        (("counting_agents.mas2j", r"counting_agents\.asl\s*#(\d+)"), ("monitor.asl", r"\bagents\((\d+)\)")),
        {"agents": SIZE},
    ),
    "w3a": _events("events_one_at_a_time"),
    "w3b": _events("events_queued"),
    "w12": Program("waits.mas2j", ("waits.asl",), (("waits.asl", r"\bwaiters\((\d+)\)"),), {"waiters": SIZE, "woken": SIZE}),
}


def find_jar(option: str | None) -> Path | None:
    """The jar given by ``--jason-jar`` or else ``PROFETA_JASON_JAR``; None when neither is set."""
    value = option if option is not None else os.environ.get(ENV_VAR)
    if not value:
        return None
    jar = Path(value).expanduser()
    if not jar.is_file():
        source = "--jason-jar" if option is not None else ENV_VAR
        raise JasonError(f"{source} names {value}, which is not a file")
    if shutil.which("java") is None:
        raise JasonError("measuring Jason needs `java` (Java 21 or newer) on PATH, and there is none")
    return jar.resolve()


def java_version() -> str:
    """The first line of ``java -version`` (which Java ran Jason)."""
    proc = subprocess.run(["java", "-version"], capture_output=True, text=True)
    lines = (proc.stderr or proc.stdout).strip().splitlines()
    return lines[0] if lines else "unknown"


def _with_size(text: str, pattern: str, size: int, where: str) -> str:
    match = re.search(pattern, text)
    if match is None:
        raise JasonError(f"{where}: no place for the size (pattern {pattern!r})")
    return text[: match.start(1)] + str(size) + text[match.end(1) :]


def _prepare(program: Program, size: int | None, into: Path) -> Path:
    for name in (program.mas2j, *program.sources):
        text = (PROGRAMS / name).read_text()
        for file, pattern in program.size_at:
            if file == name and size is not None:
                text = _with_size(text, pattern, size, f"peers/jason/{name}")
        (into / name).write_text(text)
    return into / program.mas2j


def _result_fields(output: str) -> dict[str, str]:
    lines = re.findall(r"RESULT (.*)", output)
    if not lines:
        return {}
    return dict(re.findall(r"(\w+)=(\S+)", lines[-1]))


def _run_process(cmd: list[str], cwd: Path, timeout: float, what: str) -> tuple[float, int, os.struct_rusage, str]:
    """(wall seconds, exit status, resource usage, output) of one process run to its end."""
    log = cwd / "output.log"
    timed_out = threading.Event()
    with log.open("wb") as sink:
        start = time.perf_counter()
        proc = subprocess.Popen(cmd, cwd=cwd, stdin=subprocess.DEVNULL, stdout=sink, stderr=subprocess.STDOUT)

        def kill() -> None:
            timed_out.set()
            proc.kill()

        timer = threading.Timer(timeout, kill)
        timer.start()
        try:
            _, status, usage = os.wait4(proc.pid, 0)
        finally:
            timer.cancel()
        wall = time.perf_counter() - start
    proc.returncode = os.waitstatus_to_exitcode(status)  # already reaped by wait4
    output = log.read_text(errors="replace")
    if timed_out.is_set():
        raise JasonError(f"{what} was still running after {timeout:.0f} s and was stopped; its last output:\n{output[-2000:]}")
    return wall, proc.returncode, usage, output


def measure(jar: Path, name: str, size: int | None = None, timeout: float = TIMEOUT_S, flags: tuple = ()) -> dict:
    """Run peer program ``name`` (``startup``, ``w1``, ``w2``, ``w3a``, ``w3b``) at ``size`` once (``flags``: the JVM's).

    Returns ``seconds`` (wall, the whole process), ``peak_mb``, ``cpu_s`` (user
    and system), ``agent_s`` (the span the program timed itself, when it does)
    and the program's other fields.
    Raises :class:`JasonError` when the run fails or reports the wrong outcome.
    """
    program = PROGRAMS_BY_NAME[name]
    what = f"Jason {name}" + (f" at {size:,}" if size is not None else "")
    with tempfile.TemporaryDirectory(prefix=f"bench-jason-{name}-") as tmp:
        mas2j = _prepare(program, size, Path(tmp))
        cmd = ["java", *flags, "-cp", str(jar), RUNNER, mas2j.name, "--no-net", "--log-conf", LOG_CONF]
        wall, status, usage, output = _run_process(cmd, Path(tmp), timeout, what)
    fields = _result_fields(output)
    if not fields:
        raise JasonError(f"{what} ended with status {status} and no result; its last output:\n{output[-2000:]}")
    expected = {key: str(size) if value is SIZE else value for key, value in program.expects.items()}
    missing = [key for key, value in expected.items() if key not in fields or value not in (ANY, fields[key])]
    if status != 0 or "wrong" in fields or missing:
        wanted = {key: "any" if value is ANY else value for key, value in expected.items()}
        raise JasonError(f"{what} did the wrong work (exit status {status}): expected {wanted}, got {fields}")
    # ru_maxrss is in KiB on Linux; the CPU time counts the JVM's compiler and GC threads too.
    result: dict = {"seconds": wall, "peak_mb": usage.ru_maxrss / 1024, "cpu_s": usage.ru_utime + usage.ru_stime}
    if "ns" in fields:
        result["agent_s"] = int(fields.pop("ns")) / 1e9
    result.update(fields)
    return result

