"""What an ``.asl`` recording keeps of the agents outside the system (R32): the gateway's messages, both ways.

A system of Jason agents beside ``.pfa`` agents, or talking over Zenoh,
reaches the others through its gateway (:class:`profeta_lang.asl.bridge.Bridge`).
What comes through it is input from outside, recorded like the
environment's percepts:

* ``{"r": ROUND, "t": T}``: on a virtual clock, the clock at the start of a
  round when it moved (a mixed system's clock is moved by the ``.pfa`` agents
  too, and over Zenoh by messages that came while the system waited);
* ``{"r": ROUND, "deliver": {"from", "to", "performative", "content", "id", "reply_to"}}``:
  a message handed to a mailbox at the start of round ``ROUND`` (content in
  Jason's text);
* ``{"agent": A, "r": ROUND, "send": {"to", "performative", "content", "id", "reply_to"}, "ok": B, "error": [ID, TEXT] | null}``:
  a message out, and whether the gateway took it (a ``.send`` to nobody fails);
* ``{"peers": [NAME, ...]}``: each answer to "who is out there" (``.all_names``,
  ``.broadcast``).

On replay, :class:`ReplayGateway` stands in for the bridge: no transport is
opened, messages are delivered from the recording at the rounds they came,
and each message out is checked against the recorded one and answered as
then. :func:`replay_rounds` runs the rounds, the ``.pfa`` agents of a mixed
system each from its own recording, in the order the live system ran them.
"""

from __future__ import annotations

from collections import deque
from typing import Any

from ..engine.asl.intentions import PlanFailed
from ..engine.asl.mas import Message as AslMessage
from ..engine.asl.terms import to_text

__all__ = ["AslReplayDiverged", "AslReplayEnded", "GatewayLog", "RecordingGateway", "ReplayGateway", "feed_gateway_line", "replay_rounds"]


class AslReplayEnded(BaseException):
    """The recording has no more readings: the recorded run stopped here (Ctrl-C, a crash). A BaseException: no agent's fault handler takes it."""


class AslReplayDiverged(BaseException):
    """The replay asked for something the recorded run did not (other sources, an environment that changed)."""


class GatewayLog:
    """A recording's gateway lines read back: round times, deliveries by round, sends and peer lists in order."""

    def __init__(self) -> None:
        self.times: dict[int, float] = {}
        self.deliveries: dict[int, list[dict]] = {}
        self.sends: deque = deque()
        self.peers: deque = deque()

    def last_round(self) -> int:
        """The last round a line names (how far a recording cut short goes)."""
        rounds = [*self.times, *self.deliveries, *(s[1] for s in self.sends)]
        return max(rounds) + 1 if rounds else 0

    def __bool__(self) -> bool:
        return bool(self.times or self.deliveries or self.sends or self.peers)


def _message_fields(obj: Any, keys: tuple[str, ...]) -> bool:
    return isinstance(obj, dict) and all(isinstance(obj.get(k), str) for k in keys) and (
        obj.get("reply_to") is None or isinstance(obj.get("reply_to"), str))


def feed_gateway_line(log: GatewayLog, obj: dict, bad: Any) -> bool:
    """Take one line of a recording if it is a gateway's (True); ``bad(what)`` makes the error for a bad one."""
    if "peers" in obj:
        if not isinstance(obj["peers"], list) or not all(isinstance(n, str) for n in obj["peers"]):
            raise bad('"peers" must be a list of names')
        log.peers.append(list(obj["peers"]))
        return True
    if "r" not in obj:
        return False
    r = obj["r"]
    if not isinstance(r, int) or isinstance(r, bool):
        raise bad('"r" must be a round number')
    if "deliver" in obj:
        if not _message_fields(obj["deliver"], ("from", "to", "performative", "content", "id")):
            raise bad('"deliver" needs "from", "to", "performative", "content" and "id" as strings')
        log.deliveries.setdefault(r, []).append(obj["deliver"])
    elif "send" in obj:
        if not isinstance(obj.get("agent"), str) or not _message_fields(obj["send"], ("to", "performative", "content", "id")) \
                or not isinstance(obj.get("ok"), bool):
            raise bad('a message sent needs "agent", "send" (to, performative, content, id) and "ok"')
        log.sends.append((obj["agent"], r, obj["send"], obj["ok"], obj.get("error")))
    elif "t" in obj:
        if not isinstance(obj["t"], (int, float)) or isinstance(obj["t"], bool):
            raise bad('"t" must be a time')
        log.times[r] = float(obj["t"])
    else:
        raise bad("not a line of an .asl recording")
    return True


def _sent(receiver: str, performative: str, content: Any, msg_id: str, in_reply_to: str | None) -> dict:
    return {"to": receiver, "performative": performative, "content": to_text(content), "id": msg_id,
            "reply_to": in_reply_to}


class RecordingGateway:
    """The bridge, with what passes through it written to the recording (``rec._line``)."""

    def __init__(self, inner: Any, system: Any, rec: Any, clock: Any):
        self._inner = inner
        self._system = system
        self._rec = rec
        self._clock = clock  # the clock itself, not the recording one (its readings would be recorded twice)
        self._time: float | None = None
        inner.on_deliver = self._delivered

    def drain(self) -> bool:
        if self._clock.virtual:
            t = self._clock.now()
            if t != self._time:
                self._time = t
                self._rec._line({"r": self._system.rounds, "t": t})
        return self._inner.drain()

    def _delivered(self, msg: AslMessage) -> None:
        self._rec._line({"r": self._system.rounds, "deliver": {
            "from": msg.sender, "to": msg.receiver, "performative": msg.performative,
            "content": to_text(msg.content), "id": msg.msg_id, "reply_to": msg.in_reply_to}})

    def send(self, sender: str, receiver: str, performative: str, content: Any, msg_id: str,
             in_reply_to: str | None) -> bool:
        line = {"agent": sender, "r": self._system.rounds,
                "send": _sent(receiver, performative, content, msg_id, in_reply_to)}
        try:
            ok = bool(self._inner.send(sender, receiver, performative, content, msg_id, in_reply_to))
        except PlanFailed as exc:
            self._rec._line(dict(line, ok=False, error=[exc.error, exc.msg]))
            raise
        self._rec._line(dict(line, ok=ok, error=None))
        return ok

    def peers(self) -> list[str]:
        names = list(self._inner.peers())
        self._rec._line({"peers": names})
        return names

    def __getattr__(self, name: str) -> Any:  # has_pending, close, nodes: the bridge's own
        return getattr(self._inner, name)


class ReplayGateway:
    """The agents outside, from the recording: messages delivered at their rounds, messages out checked, nothing opened."""

    def __init__(self, system: Any, rec: Any):
        self._system = system
        self._rec = rec
        self._log: GatewayLog = rec.gateway

    def _ended(self) -> BaseException:
        if self._rec.end is None:  # a recording cut short: the recorded run stopped before this
            return AslReplayEnded()
        return AslReplayDiverged("the recorded run did not get this far")

    def drain(self) -> bool:
        did = False
        parse = self._system.parse_term
        for m in self._log.deliveries.pop(self._system.rounds, ()):
            msg = AslMessage(m["from"], m["to"], m["performative"], parse(m["content"]), m["id"], m.get("reply_to"))
            did = self._system.deliver(msg) or did
        return did

    def has_pending(self) -> bool:
        return self._system.rounds in self._log.deliveries

    def send(self, sender: str, receiver: str, performative: str, content: Any, msg_id: str,
             in_reply_to: str | None) -> bool:
        sends = self._log.sends
        now = _sent(receiver, performative, content, msg_id, in_reply_to)
        if not sends:
            if self._rec.end is None:
                raise AslReplayEnded()
            raise AslReplayDiverged(f"{sender} sends {now['performative']} {now['content']} to {receiver}, "
                                    "which the recorded run did not send")
        agent, r, sent, ok, error = sends.popleft()
        if (agent, sent["to"], sent["performative"], sent["content"]) != (
                sender, receiver, performative, now["content"]):
            raise AslReplayDiverged(f"{sender} sends {performative} {now['content']} to {receiver}; the recorded "
                                    f"run's {agent} sent {sent['performative']} {sent['content']} to {sent['to']}")
        if isinstance(error, list) and len(error) == 2:
            raise PlanFailed(str(error[0]), str(error[1]))
        return ok

    def peers(self) -> list[str]:
        if not self._log.peers:
            raise self._ended()
        return self._log.peers.popleft()

    def close(self) -> None:
        pass


def replay_rounds(system: Any, rec: Any, engines: list[tuple[Any, Any]] = (), clock: Any = None) -> str:
    """Run ``system``'s recorded rounds (``"stopped"`` at ``.stopMAS``, else ``"replayed"``).

    ``engines``: the ``.pfa`` agents of a mixed system with their
    recordings, prepared for replay (:func:`~profeta_lang.replay.prepare_replay`),
    on ``clock``, the virtual clock they share; each round they take their
    cycle first, as in :class:`~profeta_lang.agents.system.System`.
    """
    from .player import _apply_input

    log: GatewayLog = rec.gateway
    end = rec.end["end"] if rec.end is not None else max(
        [log.last_round(), *(r.last_cycle for _, r in engines)])
    while system.rounds < end:
        n = system.rounds  # this round's number, as the recorder saw it
        t = log.times.get(n)
        if t is not None and clock is not None:
            clock.advance_to(t)
        for engine, recording in engines:
            c = n + 1  # the engine's cycle in this round
            if engine.halted or c > recording.last_cycle:
                continue
            t = recording.times.get(c)
            if t is not None:
                clock.advance_to(t)
            for item in recording.inputs.get(c, ()):
                _apply_input(engine, item)
            engine.step(advance_time=False)
            if engine.halted:
                engine.shutdown()
        system.round()
        if system.stopped:
            return "stopped"
    if rec.end is None:
        raise AslReplayEnded()
    return "replayed"
