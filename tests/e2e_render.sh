#!/bin/sh
# e2e_render.sh BUILD -- renders every scenes/*.scn on the machine
# ($BUILD/senko-emu -o PNG --stats JSON) and checks: exit 0, a PNG written,
# stats sane (core_words_peak <= 49152, objects/faces/lamps as in the scene
# file, pass times present, pixel counts within the picture).
# Last line: "e2e_render: N passed, M failed".
set -u
B=${1:-build}
EMU=$B/senko-emu
T=$(mktemp -d "${TMPDIR:-/tmp}/e2e_render.XXXXXX")
trap 'rm -rf "$T"' EXIT
pass=0; fail=0
bad() { fail=$((fail+1)); echo "e2e_render: FAIL: $*" >&2; }
# value of a top-level numeric field of the stats JSON
num() { sed -n "s/^ *\"$1\": *\([0-9.eE+-]*\).*/\1/p" "$2" | head -1; }
if [ ! -x "$EMU" ]; then
    echo "e2e_render: $EMU not built" >&2
    echo "e2e_render: 0 passed, 1 failed"
    exit 1
fi
# tools/mkscenes.py takes an option for none of its directories: --help
# prints its usage and writes nothing, another option is an error
here=$(pwd)
if (cd "$T" && python3 "$here/tools/mkscenes.py" --help >help.txt 2>&1) &&
    grep -q "mkscenes.py grid N OUT.scn" "$T/help.txt" && [ ! -e "$T/--help" ]; then
    pass=$((pass+1)); else bad "mkscenes.py --help: no usage, or it wrote a directory"; fi
if (cd "$T" && python3 "$here/tools/mkscenes.py" -x >/dev/null 2>&1); then
    bad "mkscenes.py -x: exit 0"; else pass=$((pass+1)); fi
[ ! -e "$T/-x" ] || bad "mkscenes.py -x wrote a directory"
for scn in scenes/*.scn; do
    [ -f "$scn" ] || continue
    n=$(basename "$scn" .scn)
    png=$T/$n.png; js=$T/$n.json
    "$EMU" "$scn" -o "$png" --stats "$js" 2>"$T/$n.err"
    rc=$?
    if [ "$rc" != 0 ]; then bad "$n: exit $rc: $(tail -3 "$T/$n.err")"; continue; fi
    if [ ! -s "$png" ] || [ "$(od -An -tx1 -N4 "$png" | tr -d ' ')" != "89504e47" ]; then
        bad "$n: no PNG written"; continue
    fi
    if [ ! -s "$js" ]; then bad "$n: no stats"; continue; fi
    ok=1
    peak=$(num core_words_peak "$js")
    if [ -z "$peak" ] || [ "$peak" -gt 49152 ]; then bad "$n: core_words_peak '$peak'"; ok=0; fi
    # what the scene file says (comments stripped)
    nl=$(sed 's/#.*//' "$scn" | grep -cE '^[[:space:]]*lamp[[:space:]]')
    nb=$(sed 's/#.*//' "$scn" | grep -cE '^[[:space:]]*box[[:space:]]')
    np=$(sed 's/#.*//' "$scn" | grep -cE '^[[:space:]]*polyhedron[[:space:]]')
    nf=$(sed 's/#.*//' "$scn" | grep -cE '^[[:space:]]*f[[:space:]]')
    for kv in "lamps $nl" "objects $((nb + np))" "faces $((6 * nb + nf))"; do
        set -- $kv
        got=$(num "$1" "$js")
        if [ "$got" != "$2" ]; then bad "$n: $1 $got, scene has $2"; ok=0; fi
    done
    for k in render_ms pass1_ms pass2_ms; do
        v=$(num "$k" "$js")
        if [ -z "$v" ]; then bad "$n: no $k"; ok=0; fi
    done
    lit=$(num pixels_lit "$js"); pen=$(num pixels_penumbra "$js"); umb=$(num pixels_umbra "$js")
    if [ -z "$lit" ] || [ -z "$pen" ] || [ -z "$umb" ] || [ $((lit + pen + umb)) -gt 262144 ] ||
        [ $((lit + pen + umb)) -eq 0 ]; then
        bad "$n: pixel counts lit '$lit' penumbra '$pen' umbra '$umb'"; ok=0
    fi
    [ "$ok" = 1 ] && pass=$((pass+1))
    echo "e2e_render: $n: peak $peak words, render $(num render_ms "$js") ms" >&2
done
echo "e2e_render: $pass passed, $fail failed"
[ "$fail" = 0 ] && [ "$pass" -gt 0 ]
