#!/bin/sh
# demo.sh BUILD -- `make demo`: the whole chain.  The machine (senko-emu)
# renders scenes/fig7d.scn and serves its frame memory over its stdio link;
# the display simulator (senko-host) started it, receives the frame, checks
# it against the machine's CRC-32 and writes out/fig7d.png, with progress
# shown (forced even when stderr is not a terminal, e.g. under make | tee).
set -u
B=${1:-build}
SCENE=${SCENE:-scenes/fig7d.scn}
OUT=${OUT:-out/fig7d.png}
for p in "$B/senko-host" "$B/senko-emu"; do
    [ -x "$p" ] || { echo "demo: $p is not built (run make)" >&2; exit 1; }
done
mkdir -p "$(dirname "$OUT")"
echo "demo: $B/senko-host -o $OUT -- $B/senko-emu $SCENE --link stdio" >&2
start=$(date +%s)
"$B/senko-host" --progress -v -o "$OUT" -- "$B/senko-emu" "$SCENE" --link stdio
rc=$?
if [ "$rc" != 0 ]; then
    echo "demo: senko-host failed (exit $rc); no picture" >&2
    exit "$rc"
fi
echo "demo: wrote $OUT in $(( $(date +%s) - start )) s" >&2
