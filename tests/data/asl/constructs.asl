// Every construct of the .asl subset once: the parser's own test program.
/* a block comment,
   over two lines */
count(0).
~raining.
price(tea, 1.5)[source(shop), fresh].
pair(-3, 1e3).
text("line\nbreak, \"quoted\", tab\t").
'Quoted Atom'.
numbers([1, 2 | T]).

double(X, Y) :- Y = X * 2.
cheap(P) :- price(P, V) & V < 2 | not price(P, _).

!start.

@boot[atomic]
+!start : count(N) & N >= 0
    <- .print("starting ", N);
       !!background;
       ?double(N, D);
       +seen(D);
       +<first; +>last;
       -old;
       -+count(N + 1);
       X = [a, b | Rest];
       N2 = (N + 1) * 2 - 3 div 2 mod 5 ** 2;
       if (N > 10) {
           .print(big)
       } elif (N > 5) {
           .print(medium);
       } else {
           .print(small)
       }
       while (count(C) & C < 3) { -+count(C + 1) }
       for (.member(M, [1, 2])) { .print(M) };
       L = .length([1, 2]);
       A = math.abs(-2);
       act(X, Rest).

@[atomic] -!start[error(E), error_msg(Msg)] <- .print("failed: ", E, Msg).
+count(N)[source(A)] : A \== self <- true; .print(N).
-count(_).
+?where(X) <- X = here.
-?where(_).
+!plans <- P = { +!g(X) : X > 1 <- .print(X); !h }; .add_plan(P); B = { a; !b }; B; T = {+!g[_|_]}; E = {}.
+!rules <- +{ twice(X, Y) :- Y = X * 2 }; -{ twice(X, Y) :- Y = X * 2 }; +{ +!dyn <- act }.
