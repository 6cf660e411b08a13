!greet.
+!greet <- .send(bob, tell, hello(alice)); .print("told bob").
