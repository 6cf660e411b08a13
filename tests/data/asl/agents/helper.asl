helper.
+!help <- .print(help).
