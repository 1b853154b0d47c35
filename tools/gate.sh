#!/bin/sh
# gate.sh -- the picture gate (docs/TEAM.md): a fixed set of frames that a
# change must leave byte-identical unless it declares a change to the maths.
#
#   sh tools/gate.sh render BUILD DIR [EMU-OPTIONS...]   render the set into DIR
#   sh tools/gate.sh compare DIR1 DIR2                  byte-compare two sets
#   sh tools/gate.sh scenes DIR                         write the set's scenes into DIR
#
# The set: the shipped scenes, `mkscenes.py hard`, random scenes 1-4, grids
# of 64 and 256 boxes; each in both shadings, span and --per-pixel (76
# frames).  EMU-OPTIONS go to every run; without a --cpu among them the
# host CPU renders (--cpu host, where senko-emu has the option), so the
# gate takes seconds; pass --cpu m68020 to gate the 68020 image.  GATE_QUICK=1
# takes the shipped scenes only (24 frames).  compare prints one line per
# differing frame and "gate: N identical, M differ"; exit 1 when any differ.
set -u
cmd=${1:-}
# gate_scenes DIR: the set's scene files (GATE_QUICK: the shipped ones)
gate_scenes() {
    mkdir -p "$1" || return 1
    cp scenes/*.scn "$1/" || return 1
    if [ "${GATE_QUICK:-0}" != 1 ]; then
        python3 tools/mkscenes.py hard "$1" >/dev/null || return 1
        for r in 1 2 3 4; do python3 tools/mkscenes.py random "$r" "$1/random$r.scn" >/dev/null || return 1; done
        python3 tools/mkscenes.py grid 64 "$1/grid64.scn" >/dev/null || return 1
        python3 tools/mkscenes.py grid 256 "$1/grid256.scn" >/dev/null || return 1
    fi
}
case "$cmd" in
scenes)
    gate_scenes "$2"
    exit $?
    ;;
render)
    B=$2; D=$3; shift 3
    [ -x "$B/senko-emu" ] || { echo "gate: $B/senko-emu is not built" >&2; exit 1; }
    case " $* " in
    *" --cpu"*) ;;
    *) if "$B/senko-emu" --help 2>/dev/null | grep -q -- "--cpu"; then set -- --cpu host "$@"; fi ;;
    esac
    S=$D/scenes
    gate_scenes "$S" || { echo "gate: cannot write the scenes into $S" >&2; exit 1; }
    fail=0
    for f in "$S"/*.scn; do
        n=$(basename "$f" .scn)
        for sh in exact paper; do
            for mode in span pp; do
                extra=""
                [ "$mode" = pp ] && extra="--per-pixel"
                if ! "$B/senko-emu" "$f" --shading "$sh" $extra "$@" -o "$D/$n-$sh-$mode.ppm" \
                        2>"$D/$n-$sh-$mode.err"; then
                    echo "gate: $n $sh $mode failed: $(tail -1 "$D/$n-$sh-$mode.err")" >&2
                    fail=1
                fi
            done
        done
    done
    exit $fail
    ;;
compare)
    A=$2; C=$3; same=0; diff=0
    for f in "$A"/*.ppm; do
        n=$(basename "$f")
        if [ -f "$C/$n" ] && cmp -s "$f" "$C/$n"; then
            same=$((same + 1))
        else
            echo "gate: $n differs"
            diff=$((diff + 1))
        fi
    done
    echo "gate: $same identical, $diff differ"
    [ "$diff" = 0 ] && [ "$same" -gt 0 ]
    ;;
*)
    echo "usage: gate.sh render BUILD DIR [EMU-OPTIONS...] | gate.sh compare DIR1 DIR2" >&2
    exit 1
    ;;
esac
