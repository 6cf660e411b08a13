#!/usr/bin/env bash
# Build the Jason 3.3.0 jar the bench measures (python -m bench --jason-jar JAR), from a source checkout.
#
#   bash bench/peers/jason/build.sh SOURCE [JAR]
#
# SOURCE: a checkout of Jason's public repository (jason-lang/jason) at tag v3.3.0, the folder
# that holds jason-interpreter/. JAR: where to write the jar (default: ./jason-3.3.0.jar).
#
# No Gradle and no Maven downloads: what Jason's build would fetch comes from the system.
#   - a JDK 17 or newer (javac, jar, java on PATH);
#   - JavaCC (Debian: the javacc package), to generate Jason's two parsers;
#   - javax.json (Debian: libjsonp-java): JSON_JARS, colon-separated, defaults to Debian's
#     /usr/share/java/javax.json-api.jar:/usr/share/java/javax.json.jar; they are put into the jar.
#
# What it does to the source, in a copy (SOURCE is left as it is):
#   - Java 21's virtual threads, used twice (asSemantics/Agent.java, infra/local/RunLocalMAS.java),
#     become daemon platform threads, so that it compiles for Java 17;
#   - jason/infra/jade/ is left out (it needs JADE, which is on no package index; nothing the
#     bench runs uses it: the bench runs the local infrastructure);
#   - the jar's manifest says Specification-Version 3.3.0, the version Jason reports (.version).
# At the end it runs a one-agent MAS that prints the version, as a check.
set -euo pipefail

if [[ $# -lt 1 || $# -gt 2 ]]; then
  echo "usage: bash $0 SOURCE [JAR]   (SOURCE: a jason-lang/jason checkout at v3.3.0)" >&2
  exit 2
fi
source_dir=$(cd "$1" && pwd)
jar_out=$(realpath -m "${2:-jason-3.3.0.jar}")
interp="$source_dir/jason-interpreter"
json_jars=${JSON_JARS:-/usr/share/java/javax.json-api.jar:/usr/share/java/javax.json.jar}
here=$(cd "$(dirname "$0")" && pwd)

[[ -d "$interp/src/main/java/jason" ]] || { echo "build.sh: $source_dir has no jason-interpreter/src/main/java/jason" >&2; exit 1; }

need() { command -v "$1" >/dev/null || { echo "build.sh: $1 is not installed ($2)" >&2; exit 1; }; }
need javac "a JDK 17 or newer"
need jar "a JDK 17 or newer"
need java "a JDK 17 or newer"
need javacc "JavaCC, e.g. the Debian package javacc"
IFS=: read -r -a json_list <<< "$json_jars"
for j in "${json_list[@]}"; do
  [[ -f "$j" ]] || { echo "build.sh: $j not found (javax.json; set JSON_JARS, or install libjsonp-java)" >&2; exit 1; }
done

work=$(mktemp -d "${TMPDIR:-/tmp}/jason-build.XXXXXX")
trap 'rm -rf "$work"' EXIT
cp -r "$interp/src/main" "$work/main"

# Java 17: the two virtual-thread uses, replaced by daemon platform threads (the patch fails
# loudly if the source does not have them as v3.3.0 does).
patch_line() {  # FILE OLD NEW
  python3 - "$@" <<'EOF'
import sys
path, old, new = sys.argv[1:]
text = open(path, encoding="utf-8").read()
if text.count(old) != 1:
    sys.exit(f"build.sh: {path}: expected `{old}` once (is this Jason v3.3.0?)")
open(path, "w", encoding="utf-8").write(text.replace(old, new))
EOF
}
patch_line "$work/main/java/jason/asSemantics/Agent.java" \
  'Executors.newScheduledThreadPool(n, Thread.ofVirtual().factory())' \
  'Executors.newScheduledThreadPool(n, r -> { Thread t = new Thread(r); t.setDaemon(true); return t; })'
patch_line "$work/main/java/jason/infra/local/RunLocalMAS.java" \
  'ag.setThread( Thread.ofVirtual().unstarted(ag) );' \
  '{ Thread t = new Thread(ag); t.setDaemon(true); ag.setThread(t); }'

echo "build.sh: generating the parsers (javacc)"
gen="$work/gen"
mkdir -p "$gen/jason/asSyntax/parser" "$gen/jason/mas2j/parser"
for grammar in asSyntax/parser/AS2JavaParser mas2j/parser/MAS2JavaParser; do
  # Its choice-conflict warnings are Jason's own (its Gradle build prints them too): kept in a log.
  javacc -OUTPUT_DIRECTORY="$gen/jason/$(dirname "$grammar")" "$work/main/javacc/jason/$grammar.jj" > "$work/javacc.log" 2>&1 \
    || { cat "$work/javacc.log" >&2; echo "build.sh: javacc failed on $grammar.jj" >&2; exit 1; }
done

echo "build.sh: compiling (javac --release 17)"
{ find "$work/main/java" -name '*.java' | grep -v '/jason/infra/jade/'; find "$gen" -name '*.java'; } > "$work/sources.txt"
javac --release 17 -encoding UTF-8 -nowarn -proc:none -cp "$json_jars" -d "$work/classes" @"$work/sources.txt" 2>&1 \
  | grep -v '^Note: ' || true
[[ -f "$work/classes/jason/infra/local/RunLocalMAS.class" ]] || { echo "build.sh: javac failed" >&2; exit 1; }

echo "build.sh: packing $jar_out"
stage="$work/stage"
mkdir -p "$stage"
cp -r "$work/classes/." "$stage/"
cp -r "$work/main/resources/." "$stage/"
for j in "${json_list[@]}"; do
  (cd "$stage" && jar --extract --file "$j") && rm -rf "$stage/META-INF"
done
cat > "$work/MANIFEST.MF" <<'EOF'
Manifest-Version: 1.0
Specification-Title: Jason Language
Specification-Version: 3.3.0
Implementation-Version: 3.3.0 (built from tag v3.3.0 with javac --release 17, bench/peers/jason/build.sh)
Main-Class: jason.infra.local.RunLocalMAS
EOF
mkdir -p "$(dirname "$jar_out")"
(cd "$stage" && jar --create --file "$jar_out" --manifest "$work/MANIFEST.MF" .)

echo "build.sh: checking it runs"
probe="$work/probe"
mkdir -p "$probe"
cp "$here/startup.asl" "$here/startup.mas2j" "$probe/"
if out=$(cd "$probe" && timeout 120 java -cp "$jar_out" jason.infra.local.RunLocalMAS startup.mas2j --no-net \
           --log-conf '$jasonJar/templates/console-info-logging.properties' 2>&1) && grep -q "version=3.3.0" <<< "$out"; then
  echo "build.sh: $jar_out is Jason 3.3.0; measure it with: python -m bench --jason-jar $jar_out"
else
  echo "build.sh: the jar was built but its check did not print version=3.3.0:" >&2
  echo "$out" | tail -20 >&2
  exit 1
fi
