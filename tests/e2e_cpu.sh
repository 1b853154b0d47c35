#!/bin/sh
# e2e_cpu.sh BUILD -- the emulated 68020 against the host CPU: the same
# firmware sources, built twice, must give byte-identical frames, identical
# lux-meter readings and identical counters (everything in --stats but
# memory and time); and the 68020's own figures and faults as the SPEC
# says.  A small set (make bench checks every shipped scene, both shadings,
# span and --per-pixel).  Prints "e2e_cpu: N passed, N failed".
set -u
B=${1:-build}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0; fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "e2e_cpu: FAIL: $*" >&2; }
EMU=$B/senko-emu
unset SENKO_CPU

[ -f "$B/senko-fw.elf" ] && ok || bad "$B/senko-fw.elf is not built"

# counters that must agree (the --stats fields the CPUs share but memory and time)
same_stats() { # host.json m68.json
    python3 - "$1" "$2" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
mem_time = {"core_words_peak", "stack_words_peak", "stack_words_limit", "heap_words_peak",
            "heap_words_limit", "heap_words_touched", "core_scene_words", "core_lamp_words",
            "core_frame_words", "core_line_words", "core_poly_words", "core_loops_words",
            "render_ms", "read_ms", "prepare_ms", "pass1_ms", "pass2_ms", "probe_ms",
            "phase_ms", "output_ms", "output_cpu_ms", "cpu"}
mem_keys = {str(k) for k in list(range(7, 14)) + [21, 22]}  # HW_MK_HEAP_PEAK .. CORE_LOOPS, CORE_NEED, CORE_FREE
bad = []
for k, v in a.items():
    if k in mem_time:
        continue
    w = b.get(k)
    if k == "measurements":
        v = {x: y for x, y in v.items() if x not in mem_keys}
        w = {x: y for x, y in (w or {}).items() if x not in mem_keys}
    if v != w:
        bad.append("%s: host %s, m68020 %s" % (k, v, w))
if a["cpu"] != "host" or b["cpu"] != "m68020":
    bad.append("cpu fields %s %s" % (a["cpu"], b["cpu"]))
for k in ("image_words", "code_words", "insns", "phase_insns", "overlays", "m68020_est_ms"):
    if k not in b:
        bad.append("no %s in the 68020's stats" % k)
if b.get("core_words_peak", 0) < b.get("image_words", 1) + b.get("stack_words_peak", 0):
    bad.append("core_words_peak %s does not hold image %s + stack %s" %
               (b.get("core_words_peak"), b.get("image_words"), b.get("stack_words_peak")))
print("\n".join(bad))
sys.exit(1 if bad else 0)
PY
}

for run in "fig7a exact" "fig7d exact" "fig7d paper"; do
    set -- $run
    n=$1; sh=$2
    "$EMU" scenes/$n.scn --cpu host --shading $sh -o "$T/$n-$sh-host.ppm" --stats "$T/$n-$sh-host.json" \
        2>"$T/err" || bad "$n $sh: host run failed: $(tail -1 "$T/err")"
    "$EMU" scenes/$n.scn --cpu m68020 --shading $sh -o "$T/$n-$sh-m68.ppm" --stats "$T/$n-$sh-m68.json" \
        2>"$T/err" || bad "$n $sh: 68020 run failed: $(tail -1 "$T/err")"
    if cmp -s "$T/$n-$sh-host.ppm" "$T/$n-$sh-m68.ppm"; then ok; else bad "$n $sh: frames differ"; fi
    if out=$(same_stats "$T/$n-$sh-host.json" "$T/$n-$sh-m68.json"); then ok; else
        bad "$n $sh: stats differ: $out"; fi
done

# the lux meter: identical readings, in both shadings
cat >"$T/points.txt" <<'EOF'
1.0 1.0 0.0 0 0 1
2.0 2.5 0.75 0 0 1
0.5 3.9 1.2 0 -1 0
3.0 0.7 0.0 0 0 1
EOF
for sh in exact paper; do
    "$EMU" scenes/fig7d.scn --cpu host --shading $sh --probe "$T/points.txt" >"$T/p-host" 2>"$T/err" &&
        "$EMU" scenes/fig7d.scn --cpu m68020 --shading $sh --probe "$T/points.txt" >"$T/p-m68" 2>"$T/err" ||
        bad "probe $sh failed: $(tail -1 "$T/err")"
    if [ -s "$T/p-host" ] && cmp -s "$T/p-host" "$T/p-m68"; then ok; else bad "probe $sh: readings differ"; fi
done

# the work-plane grid and the false-colour view (issue 10's firmware) on
# both CPUs: the CSV and the frame identical
"$EMU" scenes/fig7a.scn --cpu host --grid 0.2,0.4,1.8,1.6,0.75,0.2 >"$T/g-host" 2>"$T/err" &&
    "$EMU" scenes/fig7a.scn --cpu m68020 --grid 0.2,0.4,1.8,1.6,0.75,0.2 >"$T/g-m68" 2>"$T/err" ||
    bad "grid failed: $(tail -1 "$T/err")"
if [ -s "$T/g-host" ] && cmp -s "$T/g-host" "$T/g-m68"; then ok; else bad "grid: the CSVs differ"; fi
"$EMU" scenes/fig7c.scn --cpu host --view falsecolor --contours 6 -o "$T/fc-host.ppm" 2>"$T/err" &&
    "$EMU" scenes/fig7c.scn --cpu m68020 --view falsecolor --contours 6 -o "$T/fc-m68.ppm" 2>"$T/err" ||
    bad "falsecolor failed: $(tail -1 "$T/err")"
if [ -s "$T/fc-host.ppm" ] && cmp -s "$T/fc-host.ppm" "$T/fc-m68.ppm"; then ok; else
    bad "falsecolor: frames differ"; fi

# the default CPU is the 68020 (SENKO_CPU unset), and --stats says so
"$EMU" scenes/fig7a.scn --max-insns 1000000 --stats "$T/d.json" 2>"$T/err"
rc=$?
grep -q '"cpu": "m68020"' "$T/d.json" && ok || bad "the default CPU is not the 68020"
# a runaway stops at --max-insns: exit 3, the PC named
[ "$rc" = 3 ] && grep -q "instruction limit reached: more than 1000000 instructions (--max-insns)" "$T/err" &&
    grep -q "at PC 0x" "$T/err" && ok || bad "--max-insns: rc $rc, $(tail -1 "$T/err")"
# an image too large for the core: exit 3 before the run
"$EMU" scenes/fig7a.scn --core-words 20000 2>"$T/err"
rc=$?
[ "$rc" = 3 ] && grep -q "core exhausted: the firmware image needs" "$T/err" && ok ||
    bad "small core: rc $rc, $(tail -1 "$T/err")"
# no image: exit 1 with the places it looked
"$EMU" scenes/fig7a.scn --image "$T/none.elf" 2>"$T/err"
rc=$?
[ "$rc" = 1 ] && grep -q "cannot load the firmware image" "$T/err" && ok ||
    bad "missing image: rc $rc, $(tail -1 "$T/err")"
# options for the 68020 only
"$EMU" scenes/fig7a.scn --cpu host --max-insns 5 2>"$T/err"
[ $? = 1 ] && grep -q "only with --cpu m68020" "$T/err" && ok || bad "--cpu host --max-insns accepted"
"$EMU" scenes/fig7a.scn --cpu z80 2>"$T/err"
[ $? = 1 ] && grep -q "must be m68020 or host" "$T/err" && ok || bad "--cpu z80 accepted"
# SENKO_CPU=host changes the default
SENKO_CPU=host "$EMU" scenes/fig7a.scn --stats "$T/h.json" 2>/dev/null
grep -q '"cpu": "host"' "$T/h.json" && ok || bad "SENKO_CPU=host ignored"
# a bad scene is exit 2 on the 68020 too, with FILE:LINE:COL
printf 'senko 1\ncamera eye 0 0 1 look 1 1 1 fov 40\nbox b min 0 0 0 max 1 1 1 color 2 0 0\nend\n' >"$T/bad.scn"
"$EMU" "$T/bad.scn" 2>"$T/err"
[ $? = 2 ] && grep -q "bad.scn:3:" "$T/err" && ok || bad "bad scene on the 68020: $(tail -1 "$T/err")"
# --profile names functions
"$EMU" scenes/fig7a.scn --max-insns 3000000 --profile "$T/prof" 2>/dev/null
grep -q "scn_read" "$T/prof" && ok || bad "--profile has no scn_read"

echo "e2e_cpu: $pass passed, $fail failed"
[ "$fail" = 0 ]
