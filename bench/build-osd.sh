#!/bin/sh
# Builds bench/osd_bench.cpp (the OpenSubdiv peers of `ccsubdiv bench`) into build/osd_bench,
# only when the binary is missing or older than the source. Needs g++ and OpenSubdiv 3.5
# (Debian: libosd-dev); `make bench` installs them when missing.
set -eu
ROOT=$(CDPATH= cd -- "$(dirname -- "$0")/.." && pwd)
SRC="$ROOT/bench/osd_bench.cpp"
OUT="$ROOT/build/osd_bench"
CXX=${CXX:-g++}
if [ -x "$OUT" ] && [ ! "$SRC" -nt "$OUT" ]; then
    exit 0
fi
mkdir -p "$ROOT/build"
if ! "$CXX" -O2 -std=c++17 "$SRC" -o "$OUT.tmp" -losdCPU -pthread; then
    rm -f "$OUT.tmp"
    echo "osd_bench build: compilation failed (needs g++ and libosd-dev, which provides libosdCPU)" >&2
    exit 1
fi
mv -f "$OUT.tmp" "$OUT"
echo "osd_bench build: built $OUT" >&2
