// A file with a syntax error, for the REPL's load.
+!g <- .print("x"
