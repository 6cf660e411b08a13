"""Runs one Zenoh scenario of tests/test_zenoh.py: agents as `profeta run` processes on 127.0.0.1.

    python driver.py SCENARIO     -> prints one JSON object: each agent's exit code, stdout and stderr

The test runs it inside a private network namespace when the machine allows
(`unshare -n`, loopback brought up), so that nothing can leave the machine;
in any case every endpoint is on 127.0.0.1 and multicast scouting is off.
"""

import json
import os
import signal
import socket
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
PROFETA = [sys.executable, "-m", "profeta_lang.cli", "run"]


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start(name, program, *endpoints, **env):
    args = PROFETA + (["--name", name] if name else []) + list(endpoints) + [os.path.join(HERE, program)]
    return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=dict(os.environ, **env))


def wait_line(proc, text, timeout=30):
    deadline = time.monotonic() + timeout
    lines = []
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            break
        lines.append(line)
        if text in line:
            return "".join(lines)
    raise SystemExit(f"{text!r} never came: {''.join(lines)!r}")


def finish(procs, timeout=60, seen=None):
    out = {}
    for name, proc in procs.items():
        stdout, stderr = proc.communicate(timeout=timeout)
        out[name] = {"rc": proc.returncode, "out": (seen or {}).get(name, "") + stdout, "err": stderr}
    return out


def main(scenario):
    port = free_port()
    listen, connect = f"--listen=tcp/127.0.0.1:{port}", f"--connect=tcp/127.0.0.1:{port}"
    if scenario == "two":
        procs = {"pinger": start("pinger", "pinger.pfa", listen)}
        time.sleep(0.3)
        procs["ponger"] = start("ponger", "ponger.pfa", connect)
        return finish(procs)
    if scenario == "three":
        procs = {"pinger": start("pinger", "pinger.pfa", listen, PONGERS="2")}
        time.sleep(0.3)
        procs["ponger1"] = start("ponger1", "ponger.pfa", connect)
        procs["ponger2"] = start("ponger2", "ponger.pfa", connect)
        return finish(procs)
    if scenario == "lost":
        watcher = start("watcher", "watcher.pfa", listen)
        time.sleep(0.3)
        victim = start("victim", "idler.pfa", connect)
        seen = {"watcher": wait_line(watcher, "sees victim")}
        victim.kill()  # no clean-up at all: the peer must notice the process is gone
        victim.wait()
        killed_at = time.monotonic()
        result = finish({"watcher": watcher}, seen=seen)
        result["watcher"]["noticed_after"] = time.monotonic() - killed_at
        return result
    if scenario == "sigint":
        a = start("a", "idler.pfa", listen)
        time.sleep(0.3)
        b = start("b", "idler.pfa", connect)
        seen = {"a": wait_line(a, "sees b"), "b": wait_line(b, "sees a")}
        sent = time.monotonic()
        for proc in (a, b):
            proc.send_signal(signal.SIGINT)
        result = finish({"a": a, "b": b}, seen=seen)
        result["took"] = time.monotonic() - sent
        return result
    if scenario == "asl":  # two Jason agents, each its own process (R32)
        procs = {"seller": start("seller", "seller.asl", listen)}
        time.sleep(0.3)
        procs["buyer"] = start("buyer", "buyer.asl", connect)
        return finish(procs)
    if scenario == "asl_pfa":  # a Jason agent and a .pfa agent (R32)
        procs = {"seller": start("seller", "seller.asl", listen)}
        time.sleep(0.3)
        procs["customer"] = start("customer", "customer.pfa", connect, "-q")
        return finish(procs)
    if scenario == "asl_mas2j":  # a .mas2j's two Jason agents in one process, recorded; a customer in another
        procs = {"shop": start(None, "shop.mas2j", listen, "--record", sys.argv[2])}
        time.sleep(0.3)
        procs["shopper"] = start("shopper", "shopper.asl", connect)
        return finish(procs)
    if scenario == "burst":  # BURST_N signals of BURST_BYTES as fast as the sender goes; it halts at once after
        extra = sys.argv[2:]  # (options for both agents: --message-limit 0)
        procs = {"sink": start("sink", "sink.pfa", listen, "--timeout", "90", *extra)}
        time.sleep(0.3)
        procs["burster"] = start("burster", "burster.pfa", connect, "--timeout", "90", *extra)
        return finish(procs, timeout=120)
    raise SystemExit(f"unknown scenario {scenario}")


if __name__ == "__main__":
    print(json.dumps(main(sys.argv[1])))
