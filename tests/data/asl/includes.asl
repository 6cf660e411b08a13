// includes a file beside it, one through the source path, one named as in Jason's jar
{ include("lib/beside.asl") }
{ include("helper.asl") }
{ include("$jasonJar/test/jason/inc/beside_jar.asl") }
mine.
