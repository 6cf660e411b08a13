+hello(Who)[source(Who)] <- .print("hello from ", Who).
