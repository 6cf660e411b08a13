// W3b: the handler of ../events.asl, with all N events queued before the first
// is handled. `++e(I)` adds the belief with a new focus (its event waits in the
// queue instead of suspending the loop), and the atomic plan keeps Jason from
// selecting any event until the loop is done. Jason takes events first in,
// first out: !!finish is queued behind the N +e events, and the -e events their
// plans raise are queued behind !finish, so !finish queues !!report behind
// those. The harness replaces the number in events(...) with the size.
events(100000).

!measure.

@queue_all[atomic]
+!measure : events(N) <-
    .nano_time(T0);
    +started(T0);
    for ( .range(I, 0, N - 1) ) {
        ++e(I);
    };
    !!finish.

+e(I) <- -e(I).

+!finish <- !!report.

+!report : started(T0) & events(N) <-
    .nano_time(T1);
    .count(e(_), Left);
    .print("RESULT events=", N, " left=", Left, " ns=", T1 - T0);
    .stopMAS.
