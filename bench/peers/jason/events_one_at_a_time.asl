// W3a: each belief event +e(I) is handled by a plan that retracts the belief
// (../events.asl). The agent feeds itself e(0) .. e(N-1): `+e(I)` keeps the
// loop's focus, so the loop waits until +e(I)'s plan has run before it adds
// the next one. The harness replaces the number in events(...) with the size.
events(100000).

!measure.

+!measure : events(N) <-
    .nano_time(T0);
    for ( .range(I, 0, N - 1) ) {
        +e(I);
    };
    .nano_time(T1);
    .count(e(_), Left);
    .print("RESULT events=", N, " left=", Left, " ns=", T1 - T0);
    .stopMAS.

+e(I) <- -e(I).
