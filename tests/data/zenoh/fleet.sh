#!/bin/sh
# The fleet as three `profeta run` processes over Zenoh on 127.0.0.1 (tests/test_fleet.py runs it
# in a private network namespace where the machine allows): prints the dispatcher's output;
# exits non-zero if any agent failed.
PYTHON="$1"
PORT=$("$PYTHON" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
run() { "$PYTHON" -m profeta_lang.cli run -q "$@"; }
run --name dispatcher --listen "tcp/127.0.0.1:$PORT" programs/fleet_dispatcher.pfa > "${TMPDIR:-/tmp}/fleet-d.$$" &
D=$!
sleep 0.5
run --name r1 --connect "tcp/127.0.0.1:$PORT" programs/fleet_forklift.pfa > /dev/null &
A=$!
run --name r2 --connect "tcp/127.0.0.1:$PORT" programs/fleet_forklift.pfa > /dev/null &
B=$!
status=0
wait $D || status=1
wait $A || status=1
wait $B || status=1
cat "${TMPDIR:-/tmp}/fleet-d.$$"
rm -f "${TMPDIR:-/tmp}/fleet-d.$$"
exit $status
