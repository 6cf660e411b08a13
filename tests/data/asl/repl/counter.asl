// A counter for the REPL's and the plugin's tests: beliefs, a rule, goals, a failure plan, a wait.
count(0).
limit(3).
done_enough :- count(N) & limit(L) & N >= L.

!start.

+!start <- .print("counting"); !tick.

+!tick : done_enough <- .print("done").
+!tick : count(N) <- -+count(N + 1); .print("tick ", N + 1); !tick.

+reset <- -+count(0); .print("reset").

+!nap(Ms) <- .wait(Ms); .print("awake after ", Ms).

+!check(X) <- X > 0; .print("positive ", X).
-!check(X) <- .print("not positive: ", X).

+!boom <- .fail.
