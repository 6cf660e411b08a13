// W2: python-agentspeak's own benchmark (examples/counting): N agents built from
// this one source, each counting to 5 through the recursive goal !count.
// The harness builds N agents with Environment.build_agents and runs them all.
init_count(0).
max_count(5).

!startcount.

+!startcount : init_count(X) & max_count(Y) <-
    +actual_count(X);
    !count.

+!count : actual_count(X) & max_count(Y) & X < Y <-
    NewCount = X + 1;
    -+actual_count(NewCount);
    !count.

+!count : actual_count(X) & max_count(Y) & X >= Y.
