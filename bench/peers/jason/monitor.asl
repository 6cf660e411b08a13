// W2: counts the agents that reported counted(5), then prints the outcome for
// the harness and stops the MAS. The harness replaces the number in agents(...)
// with the workload size. Reports arrive as achieve messages (a goal each), not
// tell: 10,000 tells of one belief would pile 10,000 source annotations on it.
// The plans are atomic so that no two reports read the same done(D).
agents(10000).
done(0).

!start.

+!start <-
    .nano_time(T0);
    +started(T0).

@report[atomic]
+!counted(C)[source(A)] : C == 5 & done(D) & agents(N) & D + 1 < N <-
    -+done(D + 1).

@last_report[atomic]
+!counted(C)[source(A)] : C == 5 & done(D) & agents(N) & D + 1 >= N & started(T0) <-
    .nano_time(T1);
    .print("RESULT agents=", D + 1, " ns=", T1 - T0);
    .stopMAS.

@wrong_count[atomic]
+!counted(C)[source(A)] <-
    .print("RESULT wrong=", A, " count=", C);
    .stopMAS(1).
