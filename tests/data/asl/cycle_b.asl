b.
{ include("cycle_a.asl") }
