// shop_clerk.asl -- knows the prices; greets a customer of another process; closes the shop when the till says so.
price(apple, 10).
+hello[source(S)] <- .print("hello from ", S); .send(S, tell, welcome).
+closing[source(T)] <- .print("closing, said ", T); .stopMAS.
