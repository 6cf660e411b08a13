"""Runs one lock-step scenario of tests/test_lockstep.py: the fleet as `profeta run` processes on 127.0.0.1.

    python driver.py fleet OUT     -> the four agents in lock-step, their traces (and w1's recording) in OUT;
                                      one JSON object
    python driver.py killed OUT    -> the same, with a worker killed in the middle of the run
    python driver.py conflict OUT  -> two tickers, each given itself first in --lockstep: both must say so
    python driver.py rounds OUT N  -> four tickers for N rounds: rounds per second (not a test: a measure)

The test runs it inside a private network namespace where the machine allows
(`unshare -n`, loopback brought up); every endpoint is on 127.0.0.1 and
multicast scouting is off in any case.
"""

import json
import os
import socket
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
PROFETA = [sys.executable, "-m", "profeta_lang.cli", "run", "-q"]
FLEET = ["dispatcher", "w1", "w2", "w3"]


def free_ports(n):
    socks = [socket.socket() for _ in range(n)]
    for s in socks:
        s.bind(("127.0.0.1", 0))
    ports = [s.getsockname()[1] for s in socks]
    for s in socks:
        s.close()
    return ports


def start(i, ports, out, *extra, program=None):
    name = FLEET[i]
    program = program or ("dispatcher.pfa" if name == "dispatcher" else "worker.pfa")
    args = PROFETA + ["--name", name, "--lockstep", ",".join(FLEET), "--timeout", "60",
                      f"--listen=tcp/127.0.0.1:{ports[i]}"]
    args += [f"--connect=tcp/127.0.0.1:{p}" for p in ports[:i]]
    if out is not None:
        args += ["--trace-json", os.path.join(out, f"{name}.jsonl")]
    args += [*extra, os.path.join(HERE, program)]
    env = dict(os.environ, PYTHONPATH=HERE + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)


def main(scenario, out):
    ports = free_ports(len(FLEET))
    if scenario == "rounds":
        return rounds(ports, out, int(sys.argv[3]))
    if scenario == "conflict":
        procs = {"w1": start(1, ports, None, "--lockstep", "w1,dispatcher", program="ticker.pfa"),
                 "dispatcher": start(0, ports, None, "--lockstep", "dispatcher,w1", program="ticker.pfa")}
        return {name: {"rc": proc.wait(timeout=120), "err": proc.stderr.read()} for name, proc in procs.items()}
    began = time.monotonic()
    # The last worker first: a follower started before its leader waits for it.
    procs = {FLEET[i]: start(i, ports, out, *(["--record", os.path.join(out, "w1.rec")] if i == 1 else []))
             for i in (3, 2, 1, 0)}
    if scenario == "killed":
        victim = procs["w2"]
        line = victim.stdout.readline()  # its first line: the run is under way
        victim.kill()
        victim.wait()
        seen = {"w2": line}
    else:
        seen = {}
    result = {}
    for name, proc in procs.items():
        stdout, stderr = proc.communicate(timeout=120)
        result[name] = {"rc": proc.returncode, "out": seen.get(name, "") + stdout, "err": stderr}
    result["took"] = time.monotonic() - began
    return result


def rounds(ports, out, n):
    """Four tickers (no traces), the leader stopping after ``n`` rounds: exit codes and the wall time of the whole run.

    Two runs of different ``n`` give the cost of a round (their start-up cancels out).
    """
    began = time.monotonic()
    procs = {FLEET[i]: start(i, ports, None, "--max-cycles", str(n), program="ticker.pfa") for i in (3, 2, 1, 0)}
    result = {name: [proc.communicate(timeout=300)[1], proc.returncode] for name, proc in procs.items()}
    result["took"] = time.monotonic() - began
    return result


if __name__ == "__main__":
    print(json.dumps(main(sys.argv[1], sys.argv[2])))
