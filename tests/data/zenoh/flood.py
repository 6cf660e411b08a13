"""Floods an agent with bad traffic over Zenoh: tests/test_fleet_guard.py (run in a private network namespace).

    python flood.py   -> one JSON object: the agent's exit code, stdout, stderr and peak memory

A raw Zenoh session (not an agent: it only holds a liveliness token so that
the agent sees it) sends, as "mallory": bytes that are not JSON, JSON of the
wrong shape, a 2 MB payload, then a flood of valid signals far faster than
the agent's allowance, and at last, after a pause, a valid "achieve finish".
Every endpoint is on 127.0.0.1; multicast scouting is off.
"""

import json
import os
import resource
import socket
import subprocess
import sys
import time

import zenoh

from profeta_lang.agents.keys import message_key

HERE = os.path.dirname(os.path.abspath(__file__))
FLEET = "guardtest"
FLOOD = 20_000
RATE = 100


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def inbox_key(to, sender):
    return message_key(FLEET, to, sender)


def message(n, performative, name, args):
    return json.dumps({"id": f"mallory:{n}", "from": "mallory", "to": "b", "performative": performative,
                       "name": name, "args": args}).encode()


def main():
    port = free_port()
    agent = subprocess.Popen(
        [sys.executable, "-m", "profeta_lang.cli", "run", "--name", "b", "--fleet", FLEET,
         f"--listen=tcp/127.0.0.1:{port}", "--message-rate", str(RATE), "--timeout", "60",
         os.path.join(HERE, "guarded.pfa")],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(0.5)
    config = zenoh.Config()
    config.insert_json5("mode", '"peer"')
    config.insert_json5("scouting/multicast/enabled", "false")
    config.insert_json5("scouting/gossip/enabled", "false")
    config.insert_json5("connect/endpoints", json.dumps([f"tcp/127.0.0.1:{port}"]))
    session = zenoh.open(config)
    token = session.liveliness().declare_token(f"{FLEET}/alive/mallory")
    seen = agent.stdout.readline()  # "sees mallory": the agent's session hears this one
    publisher = session.declare_publisher(inbox_key("b", "mallory"))
    publisher.put(b"\xff{not json")
    publisher.put(b'{"id": "mallory:0", "performative": "tell"}')
    publisher.put(b"x" * 2_000_000)
    started = time.monotonic()
    for n in range(FLOOD):
        publisher.put(message(n + 1, "signal", "ping", [n]))
    flood_s = time.monotonic() - started
    time.sleep(1.5)  # the allowance fills again
    publisher.put(message(FLOOD + 1, "achieve", "finish", []))
    try:
        out, err = agent.communicate(timeout=60)
    finally:
        token.undeclare()
        session.close()
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    return {"rc": agent.returncode, "out": seen + out, "err": err, "flood_s": flood_s, "peak_mb": peak,
            "flood": FLOOD, "rate": RATE}


if __name__ == "__main__":
    print(json.dumps(main()))
