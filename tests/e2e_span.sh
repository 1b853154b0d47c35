#!/bin/sh
# e2e_span.sh BUILD -- pass 2's span interpolation of fully lit pixels
# (firmware/shade.c) against the per-pixel evaluation (--per-pixel, the
# HW_SW_PER_PIXEL switch): every shipped scene and the picture gate's
# generated ones (mkscenes.py hard, random 1-4, grid 64 and 256) and the
# grid-dense 64 and 256, both shadings, must give a byte-identical frame
# and the same pixel counts.  And the interpolation must save its work:
# on fig7d at most EVALS_PER_LIT lamp-kernel evaluations per lit pixel
# (stats lamp_evals / pixels_lit; 0.156 measured, 0.205 before knots were
# tested for smoothness among themselves, docs/algorithm.md "shade.c").
# Last line: "e2e_span: N passed, M failed".
set -u
B=${1:-build}
EMU=$B/senko-emu
EVALS_PER_LIT=0.17
T=$(mktemp -d "${TMPDIR:-/tmp}/e2e_span.XXXXXX")
trap 'rm -rf "$T"' EXIT
pass=0; fail=0
bad() { fail=$((fail+1)); echo "e2e_span: FAIL: $*" >&2; }
counts() { grep -E '"pixels_(lit|penumbra|umbra)"' "$1" | tr -d ' \n'; }
stat() { sed -n "s/.*\"$2\": *\([0-9]*\).*/\1/p" "$1"; }
if [ ! -x "$EMU" ]; then
    echo "e2e_span: $EMU not built" >&2
    echo "e2e_span: 0 passed, 1 failed"
    exit 1
fi
S=$T/scenes
GATE_QUICK=0 sh tools/gate.sh scenes "$S" &&
python3 tools/mkscenes.py dense 64 "$S/dense64.scn" >/dev/null &&
python3 tools/mkscenes.py dense 256 "$S/dense256.scn" >/dev/null ||
    bad "the gate's scenes or grid-dense could not be written"
for scn in "$S"/*.scn; do
    n=$(basename "$scn" .scn)
    for sh in exact paper; do
        a=$T/$n-$sh-span; b=$T/$n-$sh-pp
        if ! "$EMU" "$scn" --cpu host --shading $sh -o "$a.ppm" --stats "$a.json" 2>"$a.err" ||
           ! "$EMU" "$scn" --cpu host --shading $sh --per-pixel -o "$b.ppm" --stats "$b.json" 2>"$b.err"; then
            bad "$n $sh: run failed: $(tail -2 "$a.err" "$b.err")"; continue
        fi
        if ! cmp -s "$a.ppm" "$b.ppm"; then
            bad "$n $sh: interpolated frame differs from the per-pixel frame in $(cmp -l "$a.ppm" "$b.ppm" | wc -l) bytes"; continue
        fi
        if [ "$(counts "$a.json")" != "$(counts "$b.json")" ]; then
            bad "$n $sh: pixel counts differ: $(counts "$a.json") vs $(counts "$b.json")"; continue
        fi
        pass=$((pass+1))
    done
done
j=$T/fig7d-exact-span.json
if [ -f "$j" ]; then
    ev=$(stat "$j" lamp_evals); lit=$(stat "$j" pixels_lit)
    if [ -n "$ev" ] && [ -n "$lit" ] && [ "$lit" -gt 0 ] &&
       awk -v e="$ev" -v l="$lit" -v m="$EVALS_PER_LIT" 'BEGIN { exit !(e / l <= m) }'; then
        echo "e2e_span: fig7d: $ev lamp evaluations for $lit lit pixels ($(awk -v e="$ev" -v l="$lit" 'BEGIN { printf "%.3f", e / l }') each, <= $EVALS_PER_LIT)"
        pass=$((pass+1))
    else
        bad "fig7d: ${ev:-?} lamp evaluations for ${lit:-?} lit pixels: more than $EVALS_PER_LIT each"
    fi
else
    bad "fig7d: no stats"
fi
echo "e2e_span: $pass passed, $fail failed"
[ "$fail" = 0 ]
