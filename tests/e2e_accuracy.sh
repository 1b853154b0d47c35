#!/bin/sh
# e2e_accuracy.sh BUILD -- the firmware against senko-ref (tests/accuracy.py):
# every shipped scene and generated ones, both shading modes, pictures and
# lux-meter probes.  Writes BUILD/accuracy.json.
exec python3 tests/accuracy.py "${1:-build}" --seeds 6 --json "${1:-build}/accuracy.json"
