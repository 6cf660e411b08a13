a.
{ include("cycle_b.asl") }
