// W12: N intentions, each waiting on its own event with .wait, woken in random order
// (workloads/w12_waits.py). The agent starts N intentions !!waiter(I), each suspended
// in `.wait({+ping(I)})`; then it adds ping(I) for a shuffled list of the I, waiting
// after each until the intention it wakes has added woken(I) (as W3a feeds its events;
// `.wait(woken(I))`, a condition: the woken intention may run before this one waits).
// The harness replaces the number in waiters(...) with the size.
waiters(1000).

!measure.

+!measure : waiters(N) <-
    for ( .range(I, 0, N - 1) ) {
        !!waiter(I);
    };
    .wait(200);
    .findall(I, .range(I, 0, N - 1), All);
    .shuffle(All, Order);
    .nano_time(T0);
    for ( .member(I, Order) ) {
        +ping(I);
        .wait(woken(I));
    };
    .nano_time(T1);
    .count(woken(_), Done);
    .print("RESULT waiters=", N, " woken=", Done, " ns=", T1 - T0);
    .stopMAS.

+!waiter(I) <- .wait({+ping(I)}); +woken(I).
