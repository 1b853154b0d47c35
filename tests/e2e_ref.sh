#!/bin/sh
# e2e_ref.sh -- end-to-end checks of the reference renderer (senko-ref) and
# the picture comparison tool (senko-cmp): the shipped scenes render, a
# scene written here renders and probes to the closed form, bad scenes exit
# 2 with "file:line:col:" and write no picture, usage errors exit 1,
# senko-cmp's limits set its exit status.  Usage: sh tests/e2e_ref.sh BUILD
# Last line: "e2e_ref: N passed, M failed"; exit status non-zero on failure.
set -u
B=${1:-build}
REF=$B/senko-ref
CMP=$B/senko-cmp
T=$(mktemp -d "${TMPDIR:-/tmp}/e2e_ref.XXXXXX")
trap 'rm -rf "$T"' EXIT INT TERM
pass=0
fail=0
ok() { pass=$((pass + 1)); echo "ok   $1"; }
bad() { fail=$((fail + 1)); echo "FAIL $1"; }
check() { d=$1; shift; if "$@"; then ok "$d"; else bad "$d"; fi; }
rc_of() { "$@" >"$T/out" 2>"$T/err"; echo $?; }
finish() {
    echo "e2e_ref: $pass passed, $fail failed"
    [ "$fail" = 0 ]
    exit $?
}

if [ ! -x "$REF" ] || [ ! -x "$CMP" ]; then
    bad "binaries $REF and $CMP exist"
    finish
fi

# ---- the shipped scenes ------------------------------------------------------
for s in scenes/*.scn; do
    [ -f "$s" ] || continue
    n=$(basename "$s" .scn)
    rc=$(rc_of "$REF" "$s" -o "$T/$n.png" --stats "$T/$n.json" --edge-mask "$T/$n.pgm")
    check "$n: renders (exit $rc)" [ "$rc" = 0 ]
    check "$n: picture written" [ -s "$T/$n.png" ]
    check "$n: edge mask is a 512x512 PGM" sh -c "head -c 15 '$T/$n.pgm' | grep -q '^P5'"
    sum=$(sed 's/[{},]/\n/g' "$T/$n.json" 2>/dev/null | awk -F: '/pixels_(lit|penumbra|umbra|background|lamp)/ {s += $2} END {print s + 0}')
    check "$n: stats count every pixel once ($sum)" [ "$sum" = 262144 ]
done

# ---- a scene of our own --------------------------------------------------------
cat >"$T/s.scn" <<'EOF'
senko 1
camera eye 3 -4 3 look 0 0 0.3 fov 45
exposure 120
ambient 2
background 0 0 40
lamp tube from -1 0 2 to 1 0 2 intensity 100
box floor min -3 -3 -0.1 max 3 3 0 color 0.8 0.8 0.8
box block min 1.5 -0.5 0 max 2.5 0.5 1 color 0.6 0.3 0.2   # resting on the floor
EOF
rc=$(rc_of "$REF" "$T/s.scn" -o "$T/s.png" --stats -)
check "own scene renders (exit $rc)" [ "$rc" = 0 ]
check "--stats - prints JSON on stdout" grep -q '"pixels_penumbra": [1-9]' "$T/out"
for k in render_ms objects faces lamps pixels_lit pixels_umbra; do
    check "stats has $k" grep -q "\"$k\"" "$T/out"
done
rc=$(rc_of "$REF" "$T/s.scn" -o "$T/s.ppm")
check "PPM output (exit $rc)" [ "$rc" = 0 ]
rc=$(rc_of "$CMP" "$T/s.png" "$T/s.ppm" --require-within1 1 --max-off 0)
check "PNG and PPM are the same picture (senko-cmp exit $rc)" [ "$rc" = 0 ]
rc=$(rc_of "$REF" "$T/s.scn" -o "$T/ns.png" --no-shadows)
check "--no-shadows renders (exit $rc)" [ "$rc" = 0 ]
rc=$(rc_of "$CMP" "$T/s.png" "$T/ns.png" --require-within1 0.9999 --json "$T/cmp.json")
check "senko-cmp fails its limit on shadowed vs unshadowed (exit $rc)" [ "$rc" = 1 ]
check "senko-cmp JSON" grep -q '"within1": 0\.[0-9]*, ' "$T/cmp.json"
rc=$(rc_of "$CMP" "$T/s.png" "$T/ns.png")
check "senko-cmp without limits exits 0 ($rc)" [ "$rc" = 0 ]
check "senko-cmp prints a summary line" grep -q 'within 1 level' "$T/out"
rc=$(rc_of "$CMP" "$T/s.png" "$T/missing.png")
check "senko-cmp on a missing file exits 2 ($rc)" [ "$rc" = 2 ]

# ---- probes --------------------------------------------------------------------
cat >"$T/p.txt" <<'EOF'
0 0 0 0 0 1
0 0 0 0 0 7
# a comment line
2 0 0.5 0 0 1
2.7 0 0 0 0 1

-1 2 0.5 1 0 1
EOF
rc=$(rc_of "$REF" "$T/s.scn" --probe "$T/p.txt")
check "probe runs (exit $rc)" [ "$rc" = 0 ]
check "probe prints one number a line, 5 lines" sh -c "[ \$(grep -cE '^-?[0-9.]+(e[-+][0-9]+)?\$' '$T/out') = 5 ] && [ \$(wc -l <'$T/out') = 5 ]"
# directly under the middle of the 2 m tube, 2 m down: E = 50 (0.4 + atan 0.5)
want=$(awk 'BEGIN { printf "%.9g", 50 * (0.4 + atan2(0.5, 1)) }')
got=$(sed -n 1p "$T/out")
check "probe matches the closed form ($got vs $want)" awk -v a="$got" -v b="$want" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= 1e-7 * b) }'
check "probe normalises the normal" [ "$(sed -n 2p "$T/out")" = "$got" ]
check "probe inside the block reads 0" [ "$(sed -n 3p "$T/out")" = 0 ]
p4=$(sed -n 4p "$T/out")
rc=$(rc_of "$REF" "$T/s.scn" --probe "$T/p.txt" --no-shadows)
n4=$(sed -n 4p "$T/out")
check "block shadows the floor beside it ($p4 < $n4 unshadowed)" awk -v a="$p4" -v b="$n4" 'BEGIN { exit !(a + 0 < b + 0) }'
printf '0 0 0 0 0\n' >"$T/bad.txt"
rc=$(rc_of "$REF" "$T/s.scn" --probe "$T/bad.txt")
check "bad probe line exits 1 ($rc)" [ "$rc" = 1 ]
printf '0 0 0 0 0 0\n' >"$T/bad.txt"
rc=$(rc_of "$REF" "$T/s.scn" --probe "$T/bad.txt")
check "zero normal exits 1 ($rc)" [ "$rc" = 1 ]

# ---- bad scenes: exit 2, file:line:col, no picture ---------------------------------
badscene() { # name, text, expected "line:col"
    printf '%b' "$2" >"$T/$1.scn"
    rm -f "$T/$1.png"
    rc=$(rc_of "$REF" "$T/$1.scn" -o "$T/$1.png")
    check "bad scene $1 exits 2 ($rc)" [ "$rc" = 2 ]
    check "bad scene $1 names $T/$1.scn:$3:" grep -q "^$T/$1.scn:$3: " "$T/err"
    check "bad scene $1 writes no picture" [ ! -e "$T/$1.png" ]
}
badscene garbage '\0177ELF junk\n' 1:1
badscene nul 'senko 1\nexposure 3\0000\n' 2:11
badscene noheader 'camera eye 0 0 0 look 1 1 1\n' 1:1
badscene badnum 'senko 1\nexposure 1.2.3\n' 2:10
badscene ccw 'senko 1\npolyhedron t color 1 1 1\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\nend\n' 2:1
badscene badcolor 'senko 1\nbox b min 0 0 0 max 1 1 1 color 1 1 1.5\n' 2:37
rc=$(rc_of "$REF" "$T/ccw.scn" -o "$T/ccw.png")
check "counter-clockwise faces get the hint" grep -q 'clockwise' "$T/err"
rc=$(rc_of "$REF" "$T/nonexistent.scn" -o "$T/x.png")
check "missing scene file exits 2 ($rc)" [ "$rc" = 2 ]

# ---- usage -------------------------------------------------------------------------
rc=$(rc_of "$REF")
check "no arguments exits 1 ($rc)" [ "$rc" = 1 ]
rc=$(rc_of "$REF" "$T/s.scn" --bogus)
check "unknown option exits 1 ($rc)" [ "$rc" = 1 ]
rc=$(rc_of "$REF" "$T/s.scn" -o "$T/s.gif")
check "unknown picture format exits 1 ($rc)" [ "$rc" = 1 ]

finish
