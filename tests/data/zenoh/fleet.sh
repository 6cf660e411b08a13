#!/bin/sh
# The fleet as three `profeta run` processes over Zenoh on 127.0.0.1 (tests/test_fleet.py runs it
# in a private network namespace where the machine allows): prints the dispatcher's output;
# exits non-zero if any agent failed. The programs run on virtual time, so the fleet runs in
# lock-step on one clock (R34), in the order of the one-process run (r1, r2, dispatcher); each
# agent connects to the others.
PYTHON="$1"
ports=$("$PYTHON" -c '
import socket
socks = [socket.socket() for _ in range(2)]
for s in socks:
    s.bind(("127.0.0.1", 0))
print(" ".join(str(s.getsockname()[1]) for s in socks))')
P1=${ports% *}
P2=${ports#* }
run() { "$PYTHON" -m profeta_lang.cli run -q --lockstep r1,r2,dispatcher --timeout 240 "$@"; }
run --name dispatcher --connect "tcp/127.0.0.1:$P1" --connect "tcp/127.0.0.1:$P2" programs/fleet_dispatcher.pfa \
    > "${TMPDIR:-/tmp}/fleet-d.$$" &
D=$!
run --name r1 --listen "tcp/127.0.0.1:$P1" programs/fleet_forklift.pfa > /dev/null &
A=$!
run --name r2 --listen "tcp/127.0.0.1:$P2" --connect "tcp/127.0.0.1:$P1" programs/fleet_forklift.pfa > /dev/null &
B=$!
status=0
wait $D || status=1
wait $A || status=1
wait $B || status=1
cat "${TMPDIR:-/tmp}/fleet-d.$$"
rm -f "${TMPDIR:-/tmp}/fleet-d.$$"
exit $status
