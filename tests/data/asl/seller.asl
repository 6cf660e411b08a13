!open.
+!open <- .print(open).
