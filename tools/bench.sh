#!/bin/sh
# bench.sh BUILD -- `make bench`: the benchmark report (tools/bench.py: the
# host CPU's figures; tools/bench_m68k.py: the emulated 68020's).
B=${1:-build}
python3 tools/bench.py "$B" || exit 1
exec python3 tools/bench_m68k.py "$B"
