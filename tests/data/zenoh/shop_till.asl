// shop_till.asl -- asks the clerk beside it (in this process) for a price, quotes it to a customer over Zenoh.
+!quote(I)[source(S)] <- .send(clerk, askOne, price(I, _), price(I, P)); .send(S, tell, quote(I, P)).
+thanks[source(S)] <- .print("thanked by ", S); .send(clerk, tell, closing).
