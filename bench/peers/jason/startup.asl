// Prints the Jason version and stops the MAS (see startup.mas2j).
!report.

+!report <-
    .version(V);
    .print("RESULT version=", V);
    .stopMAS.
