// buyer.asl -- a Jason agent over Zenoh: every performative to the seller, then done.
!start.
+!start <- .send(seller, achieve, hello);
    .send(seller, askOne, price(apple, _), price(_, P)); .print("price ", P);
    .send(seller, askOne, price(plum, _), None); .print("plum ", None);
    .send(seller, askAll, price(_, _), L); .print("all ", L);
    .send(seller, tellHow, "+!twice(X) <- .print(X); .print(X).");
    .wait(200);  // Jason's default tellHow plan adds the plan a cycle after it takes the message: an achieve
                 // arriving at once would find no plan yet (in Jason as here)
    .send(seller, achieve, twice(hi));
    .send(seller, askHow, "+!hello", Plans); .length(Plans, N); .print("plans ", N);
    .send(seller, tell, done); .wait(300); .stopMAS.
-!start <- .wait(100); !start.
