#!/bin/sh
# Builds test/conformance/osd_harness.cpp into build/osd_harness, only when the
# binary is missing or older than the source. Needs g++ and OpenSubdiv 3.5
# (Debian/Ubuntu: apt-get install libosd-dev).
set -eu

ROOT=$(CDPATH= cd -- "$(dirname -- "$0")/../.." && pwd)
SRC="$ROOT/test/conformance/osd_harness.cpp"
OUT="$ROOT/build/osd_harness"
CXX=${CXX:-g++}

if [ -x "$OUT" ] && [ ! "$SRC" -nt "$OUT" ]; then
    exit 0
fi

if ! command -v "$CXX" >/dev/null 2>&1; then
    echo "osd_harness build: '$CXX' not found; install g++ (e.g. apt-get install g++)" >&2
    exit 1
fi
if [ ! -f /usr/include/opensubdiv/far/topologyRefinerFactory.h ] &&
   ! echo '#include <opensubdiv/far/topologyRefinerFactory.h>' |
       "$CXX" -std=c++17 -E -x c++ - >/dev/null 2>&1; then
    echo "osd_harness build: OpenSubdiv headers not found; install libosd-dev (OpenSubdiv >= 3.5)" >&2
    exit 1
fi

mkdir -p "$ROOT/build"
cd "$ROOT"
# Same command as in the comment at the top of osd_harness.cpp; build to a
# temporary name so a failed build never leaves a stale binary behind.
if ! "$CXX" -O2 -std=c++17 test/conformance/osd_harness.cpp -o build/osd_harness.tmp -losdCPU; then
    rm -f build/osd_harness.tmp
    echo "osd_harness build: compilation failed (is libosd-dev, which provides libosdCPU, installed?)" >&2
    exit 1
fi
mv -f build/osd_harness.tmp build/osd_harness
echo "osd_harness build: built $OUT" >&2
