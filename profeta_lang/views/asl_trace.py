"""The trace of Jason agents (:mod:`profeta_lang.engine.asl.trace`'s records) as text or JSON lines.

Both are sinks of an :class:`~profeta_lang.engine.asl.trace.AslTracer`:
:class:`AslTextTrace` lays each record out on one line for a person (on
stderr with ``profeta run x.asl --trace``), :class:`AslJsonTrace` writes it
as one JSON object per line (``--trace-json FILE``). The fields are in
docs/trace.md, "Jason's agents".
"""

from __future__ import annotations

import json
from typing import IO, Callable

__all__ = ["AslTextTrace", "AslJsonTrace"]


def _at(record: dict, key: str = "at") -> str:
    at = record.get(key)
    return f"  [{at}]" if at else ""


def _line(r: dict) -> str | None:
    """One record's text line (without the agent's cycle header)."""
    kind = r["kind"]
    if kind == "event":
        return f"  event {r['event']}"
    if kind == "plan":
        binds = "  " + ", ".join(f"{k}={v}" for k, v in r["bindings"].items()) if r["bindings"] else ""
        return f"  plan  {r['plan']}{_at(r)}{binds}  for {r['for']}"
    if kind == "no_plan":
        return f"  plan  none {'is relevant' if r['error'] == 'no_relevant' else 'applies'} for {r['event']}"
    if kind == "step":
        return f"  step  {r['step']}"
    if kind == "belief_added":
        return f"  bel   +{r['belief']}"
    if kind == "belief_removed":
        return f"  bel   -{r['belief']}"
    if kind == "receive":
        return f"  recv  {r['message']}  from {r['from']}  ({r['id']}{', reply to ' + r['reply_to'] if r['reply_to'] else ''})"
    if kind == "send":
        return f"  send  {r['message']}  to {r['to']}  ({r['id']}{', reply to ' + r['reply_to'] if r['reply_to'] else ''})"
    if kind == "failure":
        said = f": {r['message']}" if r["message"] and r["message"] != r["error"] else ""
        return f"  fail  {r['error']}{said}{_at(r)}  in {r['goal']}"
    if kind == "intentions_dropped":
        return f"  drop  {r['count']} intention ({r['goal']}): {r['reason']}"
    if kind == "wait":
        until = f" until t={r['until']:.3f}" if r["until"] is not None else ""
        return f"  wait  {r['waiting_for']}{until}"
    return None


class AslTextTrace:
    """Writes each record as a line through ``write`` (a function taking a line); a cycle's header first."""

    def __init__(self, write: Callable[[str], None]):
        self.write = write

    def __call__(self, record: dict) -> None:
        if record["kind"] == "cycle":
            self.write(f"[{record['agent']}] cycle {record['cycle']}  t={record['time']:.3f}")
            return
        line = _line(record)
        if line is not None:
            self.write(line)


class AslJsonTrace:
    """Writes each record as one JSON object per line to ``out``."""

    def __init__(self, out: IO[str]):
        self.out = out

    def __call__(self, record: dict) -> None:
        self.out.write(json.dumps(record, ensure_ascii=False) + "\n")
