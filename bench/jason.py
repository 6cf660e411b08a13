"""Jason, the Java reference interpreter of AgentSpeak, as a third column of the benchmark.

Jason is not installed with the project: the bench measures it only when it is
given a jar (``python -m bench --jason-jar PATH`` or ``PROFETA_JASON_JAR``), which
must be Jason 3.3.0 built from its source and run with Java 17 (bench/README.md).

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


@dataclass(frozen=True)
class Program:
    """A peer program: its ``.mas2j``, the files it needs and where the size goes."""

    mas2j: str
    sources: tuple[str, ...]
    # (file, pattern): the first match of ``pattern`` in ``file`` gets the size;
    # the pattern's one group is the number to replace.
    size_at: tuple[tuple[str, str], ...] = ()


PROGRAMS_BY_NAME = {
    "startup": Program("startup.mas2j", ("startup.asl",)),
    "w1": Program("counting.mas2j", ("counting.asl",), (("counting.asl", r"\bmax_count\((\d+)\)"),)),
    "w2": Program(
        "counting_agents.mas2j",
        ("counting_agents.asl", "monitor.asl"),
        (("counting_agents.mas2j", r"counting_agents\.asl\s*#(\d+)"), ("monitor.asl", r"\bagents\((\d+)\)")),
    ),
    "w3a": Program("events_one_at_a_time.mas2j", ("events_one_at_a_time.asl",), (("events_one_at_a_time.asl", r"\bevents\((\d+)\)"),)),
    "w3b": Program("events_queued.mas2j", ("events_queued.asl",), (("events_queued.asl", r"\bevents\((\d+)\)"),)),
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
        raise JasonError("measuring Jason needs `java` (Java 17) on PATH, and there is none")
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


def _run_process(cmd: list[str], cwd: Path, timeout: float) -> tuple[float, int, os.struct_rusage, str]:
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
        raise JasonError(f"still running after {timeout:.0f} s, stopped; its last output:\n{output[-2000:]}")
    return wall, proc.returncode, usage, output


def measure(jar: Path, name: str, size: int | None = None, timeout: float = TIMEOUT_S) -> dict:
    """Run peer program ``name`` (``startup``, ``w1``, ``w2``, ``w3a``, ``w3b``) at ``size`` once.

    Returns ``seconds`` (wall, the whole process), ``peak_mb``, ``cpu_s`` (user
    and system), ``agent_s`` (the span the program timed itself, when it does)
    and the program's other fields.
    Raises :class:`JasonError` when the run fails or reports the wrong outcome.
    """
    program = PROGRAMS_BY_NAME[name]
    with tempfile.TemporaryDirectory(prefix=f"bench-jason-{name}-") as tmp:
        mas2j = _prepare(program, size, Path(tmp))
        cmd = ["java", "-cp", str(jar), RUNNER, mas2j.name, "--no-net", "--log-conf", LOG_CONF]
        wall, status, usage, output = _run_process(cmd, Path(tmp), timeout)
    fields = _result_fields(output)
    what = f"Jason {name}" + (f" at {size:,}" if size is not None else "")
    if not fields:
        raise JasonError(f"{what} ended with status {status} and no result; its last output:\n{output[-2000:]}")
    _check(name, size, fields, what, status)
    # ru_maxrss is in KiB on Linux; the CPU time counts the JVM's compiler and GC threads too.
    result: dict = {"seconds": wall, "peak_mb": usage.ru_maxrss / 1024, "cpu_s": usage.ru_utime + usage.ru_stime}
    if "ns" in fields:
        result["agent_s"] = int(fields.pop("ns")) / 1e9
    result.update(fields)
    return result


def _check(name: str, size: int | None, fields: dict[str, str], what: str, status: int) -> None:
    expected = {
        "startup": {},
        "w1": {"count": str(size)},
        "w2": {"agents": str(size)},
        "w3a": {"events": str(size), "left": "0"},
        "w3b": {"events": str(size), "left": "0"},
    }[name]
    wrong = {k: fields.get(k) for k, v in expected.items() if fields.get(k) != v}
    if wrong or "wrong" in fields or status != 0:
        raise JasonError(f"{what} did the wrong work (exit status {status}): expected {expected}, got {fields}")
    if name == "startup" and "version" not in fields:
        raise JasonError(f"{what} did not report its version: {fields}")
