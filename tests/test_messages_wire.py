"""What a message off the wire may hold (issue 30, item 3): NaN and infinity are refused at the transport.

Python's JSON reads ``NaN``, ``Infinity`` and ``1e999`` (as infinity), but a
recording, JSON too, cannot hold them: a message carrying one was acted on
in the run and left out of the recording, so the replay differed. The
transport now refuses such a payload with its warning naming the sender, as
it does any payload that is not a message; no sender of this project sends
one (``encode_value`` refuses them too).
"""

from __future__ import annotations

import pytest

from profeta_lang.agents.guard import Admission
from profeta_lang.agents.keys import message_key
from profeta_lang.agents.zenoh import decode_checked
from profeta_lang.core.messages import Message, MessageError

BAD = [b"NaN", b"Infinity", b"-Infinity", b"1e999", b"-1e999", b"[1, NaN]", b'{"tuple": [2e400]}']


def _payload(arg: bytes) -> bytes:
    return b'{"id":"m:1","from":"m","to":"a","performative":"tell","name":"x","args":[' + arg + b"]}"


@pytest.mark.parametrize("arg", BAD)
def test_a_message_with_nan_or_infinity_is_not_a_message(arg):
    with pytest.raises(MessageError, match="finite numbers only"):
        Message.decode(_payload(arg))


def test_finite_numbers_still_come_through_as_they_were_sent():
    msg = Message.decode(_payload(b"1.5e300, -0.0, 12345678901234567890, 1e-320"))
    assert msg.args == (1.5e300, -0.0, 12345678901234567890, 1e-320)
    assert Message.decode(msg.encode()) == msg


class _Payload:
    def __init__(self, data: bytes):
        self._data = data

    def __len__(self):
        return len(self._data)

    def to_bytes(self):
        return self._data


class _Sample:
    def __init__(self, data: bytes):
        self.key_expr = message_key("profeta", "a", "m")
        self.payload = _Payload(data)


class _Engine:
    name = "a"


def test_the_transport_refuses_it_with_a_warning_naming_the_sender():
    said = []
    gate = Admission(said.append)
    assert decode_checked(_Engine(), _Sample(_payload(b"NaN")), gate) is None
    assert decode_checked(_Engine(), _Sample(_payload(b"1e999")), gate) is None
    assert gate.dropped == 2
    assert said[0] == "dropped a payload that is not a message from m: NaN is not a JSON number: a message holds finite numbers only"
    ok = decode_checked(_Engine(), _Sample(_payload(b"1")), gate)
    assert ok is not None and ok.args == (1,)


def test_a_jason_agents_node_refuses_it_too():
    from profeta_lang.asl.bridge import AslNode

    node = AslNode(None, "a", None)  # its decoder is the one Zenoh calls for a Jason agent (R32)
    for arg in (b"NaN", b"1e999"):
        with pytest.raises(MessageError, match="finite numbers only"):
            node.decode_message(_payload(arg))
    asl = b'{"id":"m:1","from":"m","to":"a","performative":"tell","name":"x","args":[],"asl":{"performative":"tell","content":"x(1)","n":Infinity}}'
    with pytest.raises(MessageError, match="finite numbers only"):
        node.decode_message(asl)

