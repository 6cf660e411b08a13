// W2: python-agentspeak's own benchmark (../counting_agents.asl), each agent
// counting to 5. The one change: the last plan reports the count to the
// monitor, which is how the run knows that every agent is done.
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

+!count : actual_count(X) & max_count(Y) & X >= Y <-
    .send(monitor, achieve, counted(X)).
