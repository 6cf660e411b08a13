from_jar.
