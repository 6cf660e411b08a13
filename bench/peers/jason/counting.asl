// W1: python-agentspeak's counting benchmark (../counting.asl), plan for plan,
// under a !measure goal that times the count, prints the outcome for the
// harness and stops the MAS (Jason keeps running an idle agent otherwise).
// The harness replaces the number in max_count(...) with the workload size.
init_count(0).
max_count(1000000).

!measure.

+!measure <-
    .nano_time(T0);
    !startcount;
    .nano_time(T1);
    ?actual_count(C);
    .print("RESULT count=", C, " ns=", T1 - T0);
    .stopMAS.

+!startcount : init_count(X) & max_count(Y) <-
    +actual_count(X);
    !count.

+!count : actual_count(X) & max_count(Y) & X < Y <-
    NewCount = X + 1;
    -+actual_count(NewCount);
    !count.

+!count : actual_count(X) & max_count(Y) & X >= Y.
