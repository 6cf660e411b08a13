// seller.asl -- a Jason agent over Zenoh: answers asks from its beliefs, learns plans, ends when told done.
price(apple, 10).
price(pear, 4).
+!hello[source(S)] <- .print("hello from ", S).
+offer(P)[source(S)] <- .print("offer ", P, " from ", S);
    .send(S, askOne, budget(_), budget(B)); .print("budget of ", S, ": ", B);
    .send(S, achieve, finish); .wait(300); .stopMAS.
+done[source(S)] <- .print("done, said ", S); .stopMAS.
