// shopper.asl -- a customer in its own process: a quote from the till, a hello to the clerk, thanks to the till.
!start.
+!start <- .send(till, achieve, quote(apple)).
-!start <- .wait(100); !start.
+quote(I, P)[source(S)] <- .print(I, " costs ", P, " at ", S); .send(clerk, tell, hello).
+welcome[source(S)] <- .print("welcomed by ", S); .send(till, tell, thanks); .wait(300); .stopMAS.
