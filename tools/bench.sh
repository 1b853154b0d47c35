#!/bin/sh
# bench.sh BUILD -- `make bench`: the benchmark report (tools/bench.py).
exec python3 tools/bench.py "${1:-build}"
