// W1: python-agentspeak's counting benchmark (examples/counting/counting.asl),
// one agent counting to max_count through the recursive goal !count.
// The harness replaces the number in max_count(...) with the workload size.
init_count(0).
max_count(1000000).

!startcount.

+!startcount : init_count(X) & max_count(Y) <-
    +actual_count(X);
    !count.

+!count : actual_count(X) & max_count(Y) & X < Y <-
    NewCount = X + 1;
    -+actual_count(NewCount);
    !count.

+!count : actual_count(X) & max_count(Y) & X >= Y.
