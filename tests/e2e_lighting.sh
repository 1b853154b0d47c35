#!/bin/sh
# e2e_lighting.sh BUILD -- the work-plane grid and the false-colour view
# against senko-ref (tests/lighting.py).
exec python3 tests/lighting.py "${1:-build}"
