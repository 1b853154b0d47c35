#!/bin/sh
# e2e_span.sh BUILD -- pass 2's span interpolation of fully lit pixels
# (firmware/shade.c) against the per-pixel evaluation (--per-pixel, the
# HW_SW_PER_PIXEL switch): every shipped scene, both shadings, must give a
# byte-identical frame and the same pixel counts.
# Last line: "e2e_span: N passed, M failed".
set -u
B=${1:-build}
EMU=$B/senko-emu
T=$(mktemp -d "${TMPDIR:-/tmp}/e2e_span.XXXXXX")
trap 'rm -rf "$T"' EXIT
pass=0; fail=0
bad() { fail=$((fail+1)); echo "e2e_span: FAIL: $*" >&2; }
counts() { grep -E '"pixels_(lit|penumbra|umbra)"' "$1" | tr -d ' \n'; }
if [ ! -x "$EMU" ]; then
    echo "e2e_span: $EMU not built" >&2
    echo "e2e_span: 0 passed, 1 failed"
    exit 1
fi
for scn in scenes/*.scn; do
    n=$(basename "$scn" .scn)
    for sh in exact paper; do
        [ "$sh" = paper ] && [ "$n" != fig7a ] && [ "$n" != fig7d ] && continue
        a=$T/$n-$sh-span; b=$T/$n-$sh-pp
        if ! "$EMU" "$scn" --shading $sh -o "$a.ppm" --stats "$a.json" 2>"$a.err" ||
           ! "$EMU" "$scn" --shading $sh --per-pixel -o "$b.ppm" --stats "$b.json" 2>"$b.err"; then
            bad "$n $sh: run failed: $(tail -2 "$a.err" "$b.err")"; continue
        fi
        if ! cmp -s "$a.ppm" "$b.ppm"; then
            bad "$n $sh: interpolated frame differs from the per-pixel frame"; continue
        fi
        if [ "$(counts "$a.json")" != "$(counts "$b.json")" ]; then
            bad "$n $sh: pixel counts differ: $(counts "$a.json") vs $(counts "$b.json")"; continue
        fi
        pass=$((pass+1))
    done
done
echo "e2e_span: $pass passed, $fail failed"
[ "$fail" = 0 ]
