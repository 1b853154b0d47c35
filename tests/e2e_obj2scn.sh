#!/bin/sh
# e2e_obj2scn.sh BUILD -- senko-obj2scn: the Blender-style export
# tests/obj/cubecyl.obj (+ .mtl; tools/mkobj.py) converts to a scene that
# renders byte for byte as the hand-written tests/obj/cubecyl.scn; --up z
# on the same model written z-up gives the same scene; open and non-convex
# meshes fail (exit 2) naming the object and the face's line, and --hull
# takes them; names are made valid and unique; lamp objects become lamps;
# usage errors exit 1.  Prints "e2e_obj2scn: N passed, M failed" last.
set -u
B=${1:-build}
O2S=$B/san/senko-obj2scn   # sanitized (make test builds it)
[ -x "$O2S" ] || O2S=$B/senko-obj2scn
EMU=$B/senko-emu
T=$(mktemp -d "${TMPDIR:-/tmp}/e2e_obj2scn.XXXXXX")
trap 'rm -rf "$T"' EXIT
pass=0; fail=0
ok() { pass=$((pass+1)); }
bad() { fail=$((fail+1)); echo "e2e_obj2scn: FAIL: $*" >&2; }
for p in "$O2S" "$EMU"; do
    if [ ! -x "$p" ]; then
        echo "e2e_obj2scn: $p not built" >&2
        echo "e2e_obj2scn: 0 passed, 1 failed"; exit 1
    fi
done
# run ARGS...: rc, $T/out, $T/err
run() { "$O2S" "$@" >"$T/out" 2>"$T/err"; rc=$?; }
# fails CODE WHAT PATTERN ARGS...: exit CODE, stderr matches PATTERN, no stdout
fails() {
    want=$1; what=$2; pat=$3; shift 3
    run "$@"
    [ "$rc" = "$want" ] && ok || bad "$what: exit $rc, wanted $want ($(head -c 300 "$T/err"))"
    grep -q -- "$pat" "$T/err" && ok || bad "$what: stderr lacks '$pat': $(head -c 300 "$T/err")"
    [ -s "$T/out" ] && bad "$what: something on stdout" || ok
}

# --- the round trip ---------------------------------------------------------------
run tests/obj/cubecyl.obj -o "$T/cc.scn"
[ "$rc" = 0 ] && ok || bad "cubecyl: exit $rc: $(cat "$T/err")"
[ -s "$T/err" ] && bad "cubecyl: warnings: $(cat "$T/err")" || ok
grep -q "^polyhedron Cube_001 color 0.8 0.2 0.15$" "$T/cc.scn" && ok || bad "Cube.001: name or Kd colour"
grep -q "^polyhedron Cylinder color 0.2 0.3 0.8$" "$T/cc.scn" && ok || bad "Cylinder: name or Kd colour"
# the triangulated cylinder: 16 sides and two caps, 32 vertices
n=$(awk '/^polyhedron Cylinder/{on=1; next} on && /^  f/{n++} on && /^end/{print n; exit}' "$T/cc.scn")
[ "$n" = 18 ] && ok || bad "Cylinder: $n faces after merging, wanted 18"
"$EMU" "$T/cc.scn" -o "$T/a.ppm" 2>"$T/e1" && "$EMU" tests/obj/cubecyl.scn -o "$T/b.ppm" 2>"$T/e2" \
    && ok || bad "rendering: $(cat "$T/e1" "$T/e2")"
cmp -s "$T/a.ppm" "$T/b.ppm" && ok || bad "converted scene renders differently from tests/obj/cubecyl.scn"
# standard output when no -o
run tests/obj/cubecyl.obj
cmp -s "$T/out" "$T/cc.scn" && ok || bad "stdout differs from -o"
# the same model written z-up (OBJ y = -senko y... swap back): --up z
awk '/^v /{printf "v %s %.6f %s\n", $2, -$4, $3; next} {print}' tests/obj/cubecyl.obj >"$T/zup.obj"
sed -i 's/^mtllib .*/mtllib cubecyl.mtl/' "$T/zup.obj"
cp tests/obj/cubecyl.mtl "$T/"
run "$T/zup.obj" --up z -o "$T/zup.scn"
[ "$rc" = 0 ] && ok || bad "--up z: exit $rc: $(cat "$T/err")"
grep -v '^#' "$T/zup.scn" >"$T/zup.body"; grep -v '^#' "$T/cc.scn" >"$T/cc.body"
cmp -s "$T/zup.body" "$T/cc.body" && ok || bad "--up z on the z-up file: a different scene"
# y-up read as z-up is another (lying) scene: proves --up is used
run tests/obj/cubecyl.obj --up z -o "$T/wrong.scn"
grep -v '^#' "$T/wrong.scn" | cmp -s - "$T/cc.body" && bad "--up z ignored" || ok

# --- small models: a tetrahedron, faces as OBJ lists them -------------------------------
tet() { # tet FILE [extra lines]
    { printf '# Blender v3.6.0\no Tet\nv 0 0 0\nv 1 0 0\nv 0 0 -1\nv 0 1 0\n'
      printf 's 0\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n'; } >"$1"
}
tet "$T/tet.obj"
run "$T/tet.obj" -o "$T/tet.scn"
[ "$rc" = 0 ] && ok || bad "tetrahedron: exit $rc: $(cat "$T/err")"
grep -q "color 0.7 0.7 0.7" "$T/tet.scn" && ok || bad "no material: not grey"
"$EMU" "$T/tet.scn" -o "$T/tet.ppm" 2>"$T/e1" && ok || bad "tetrahedron scene does not render: $(cat "$T/e1")"
# one face wound the other way: turned, with a warning
sed 's/^f 2 3 4$/f 2 4 3/' "$T/tet.obj" >"$T/tet1.obj"
run "$T/tet1.obj" -o "$T/tet1.scn"
[ "$rc" = 0 ] && ok || bad "one face clockwise: exit $rc"
grep -q "tet1.obj:11: warning: object 'Tet': 1 face listed clockwise" "$T/err" && ok \
    || bad "one face clockwise: no warning naming its line: $(cat "$T/err")"
grep -v '^#' "$T/tet.scn" >"$T/t0"; grep -v '^#' "$T/tet1.scn" >"$T/t1"
cmp -s "$T/t0" "$T/t1" && ok || bad "one face clockwise: not the same solid after turning it"
# open: the floor slab without its top
sed '/^f 2\/1\/1 /d' tests/obj/cubecyl.obj >"$T/open.obj"
fails 2 "open mesh" "open.obj:[0-9]*: object 'Floor': not closed" "$T/open.obj"
run "$T/open.obj" --hull -o "$T/open.scn"
[ "$rc" = 0 ] && ok || bad "--hull on the open mesh: exit $rc: $(cat "$T/err")"
# non-convex: an L-shaped prism (two boxes' worth, as one object)
cat >"$T/ell.obj" <<'EOF'
o Ell
v 0 0 0
v 2 0 0
v 2 0 -1
v 1 0 -1
v 1 0 -2
v 0 0 -2
v 0 1 0
v 2 1 0
v 2 1 -1
v 1 1 -1
v 1 1 -2
v 0 1 -2
f 6 5 4 3 2 1
f 7 8 9 10 11 12
f 1 2 8 7
f 2 3 9 8
f 3 4 10 9
f 4 5 11 10
f 5 6 12 11
f 6 1 7 12
EOF
fails 2 "non-convex" "ell.obj:1[0-9]: object 'Ell': not convex" "$T/ell.obj"
grep -q -- "--hull" "$T/err" && ok || bad "non-convex: no hint at --hull"
run "$T/ell.obj" --hull -o "$T/ell.scn"
[ "$rc" = 0 ] && ok || bad "--hull on the L: exit $rc: $(cat "$T/err")"
# its hull: 6 faces of the L's outline ... a pentagonal prism: 7 faces, 10 vertices
nf=$(grep -c '^  f' "$T/ell.scn"); nv=$(grep -c '^  v' "$T/ell.scn")
[ "$nf" = 7 ] && [ "$nv" = 10 ] && ok || bad "hull of the L: $nf faces, $nv vertices (wanted 7, 10)"
"$EMU" "$T/ell.scn" -o "$T/ell.ppm" 2>"$T/e1" && ok || bad "hull scene does not render: $(cat "$T/e1")"

# --- names, lamps, materials -------------------------------------------------------------
{ printf 'mtllib m.mtl\n'
  for n in "Cube.001" "Cube_001" "3D text" "Lamp.tube" ; do
      printf 'o %s\n' "$n"
      printf 'v 0 0 0\nv 1 0 0\nv 0 0 -1\nv 0 1 0\n'
      printf 'usemtl Green\nf -4 -2 -3\nf -4 -3 -1\nf -4 -1 -2\nf -3 -2 -1\n'
  done; } >"$T/names.obj"
printf 'newmtl Green\nKd 0.1 0.9 0.2\n' >"$T/m.mtl"
run "$T/names.obj" -o "$T/names.scn"
[ "$rc" = 0 ] && ok || bad "names: exit $rc: $(cat "$T/err")"
for want in "polyhedron Cube_001 color 0.1 0.9 0.2" "polyhedron Cube_001_2 " "polyhedron o_3D_text "; do
    grep -q "^$want" "$T/names.scn" && ok || bad "names: no '$want'"
done
grep -q "^lamp Lamp_tube from " "$T/names.scn" && ok || bad "a lamp object is not a lamp"
grep -q "^lamp tube " "$T/names.scn" && bad "a default lamp although the OBJ has one" || ok
"$EMU" "$T/names.scn" -o "$T/names.ppm" 2>"$T/e1" && ok || bad "names scene does not render: $(cat "$T/e1")"

# --- bad input and usage --------------------------------------------------------------------
printf 'v 0 0 0\nf 1 2 3\n' >"$T/ref.obj"
fails 2 "reference to a missing vertex" "ref.obj:2: vertex reference 2" "$T/ref.obj"
printf 'v 0 0 zero\n' >"$T/num.obj"
fails 2 "bad number" "num.obj:1: expected \"v X Y Z\"" "$T/num.obj"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/x 2 3\n' >"$T/form.obj"
fails 2 "bad f form" "form.obj:4: vertex reference 1" "$T/form.obj"
printf '# nothing\n' >"$T/empty.obj"
fails 2 "no faces" "no faces" "$T/empty.obj"
fails 2 "missing file" "cannot read $T/nope.obj" "$T/nope.obj"
fails 1 "no arguments" "no OBJ file"
fails 1 "unknown option" "unknown option --frob" "$T/tet.obj" --frob
fails 1 "--up x" "--up must be y or z" "$T/tet.obj" --up x
fails 1 "two inputs" "one OBJ file at a time" "$T/tet.obj" "$T/tet.obj"
run "$T/tet.obj" -o "$T/no/such/dir/x.scn"
[ "$rc" = 1 ] && ok || bad "unwritable output: exit $rc"
[ -e "$T/no/such/dir/x.scn" ] && bad "unwritable output: a file appeared" || ok
run --help
[ "$rc" = 0 ] && grep -q "usage: senko-obj2scn" "$T/out" && ok || bad "--help"

echo "e2e_obj2scn: $pass passed, $fail failed"
[ "$fail" = 0 ]
