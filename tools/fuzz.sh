#!/bin/sh
# fuzz.sh BUILD [SECONDS] [TARGET...] -- run senko's libFuzzer targets, each
# for SECONDS (default $FUZZ_SECONDS, else 600: `make fuzz`; make test runs
# 10 through tests/e2e_fuzz.sh).  TARGETs (default: proto scene):
#
#   proto  BUILD/fuzz-proto, tests/fuzz_proto.c: the host's link decoder (block
#          search, Reed-Solomon, FCS, messages, ARQ, line code) and the
#          machine's reading of host packets.  Seeds written below.
#   scene  BUILD/fuzz-scene, tests/fuzz_scene.c: the firmware's scene reader on
#          the hw.h double.  Seeds: every shipped scene, every scene
#          tools/mkscenes.py generates (hard, random 1-8, grids of 1-256
#          boxes), and small statements of every kind; dictionary
#          tests/fuzz/scene.dict (the grammar's words).
#
# Each target starts from its committed corpus (tests/fuzz/TARGET/, the inputs
# that raised coverage, minimised) and the seeds, so the first thing every run
# does is replay all of them; new inputs go to BUILD/fuzz-corpus-TARGET/,
# crashes to BUILD/fuzz-crashes/.  FUZZ_MERGE=1: afterwards, minimise the
# committed corpus and the new inputs into tests/fuzz/TARGET/ (libFuzzer
# -merge=1 over the seeds: only inputs that add edges to them stay).  FUZZ_COVERAGE=1:
# afterwards, the line coverage all those inputs reach (llvm-cov, per file).
#
# Prints per target the executions, the coverage reached (cov: edges, ft:
# features) and the corpus, writes BUILD/fuzz.json, and ends with
# "fuzz: N passed, M failed"; exit status 1 on a finding.
set -u
B=${1:-build}
SECS=${2:-${FUZZ_SECONDS:-600}}
[ $# -ge 2 ] && shift 2 || shift $#
TARGETS=${*:-proto scene}
X=$B/fuzz-crashes
mkdir -p "$X"
pass=0; fail=0; json=""

seeds_proto() {
    python3 - "$1" <<'PY'
import os, struct, sys
d = sys.argv[1]
def w(name, b): open(os.path.join(d, name), "wb").write(b)
def pkts(mode, ps, dmg=()):   # [len][damage][bytes]
    dmg = list(dmg) + [0] * len(ps)
    return bytes([mode]) + b"".join(bytes([len(p), dmg[i]]) + p for i, p in enumerate(ps))
seq = lambda t, s, body: bytes([t]) + struct.pack("<H", s) + body
line_raw = seq(0x83, 1, struct.pack("<HHHB", 10, 0, 4, 0) + bytes(range(12)))
line_dlt = seq(0x83, 2, struct.pack("<HHHB", 11, 5, 70, 1) + bytes([0xFE, 9, 9, 9, 0x45, 0x80 | 33, 0x88, 0x3F, 0x03]))
begin = seq(0x82, 3, struct.pack("<I", 1))
end = seq(0x84, 4, struct.pack("<II", 1, 0x12345678))
halt = seq(0x85, 5, b"\0")
w("rx-packets", pkts(64, [begin, line_raw, line_dlt, end, halt]))
w("rx-reordered", pkts(64, [line_dlt, begin, line_raw, halt, end]))
w("rx-damaged", pkts(64, [begin, line_raw, line_dlt, end, halt], [3, 16, 17, 0x45, 0xE2]))
w("tx-damaged", pkts(192, [bytes([0x40]) + b"SNK" + bytes([2, 1, 32]) + struct.pack("<I", 7)], [5]))
w("rx-garbage", bytes([0]) + os.urandom(600))
w("rx-syncs", bytes([0]) + b"\x1a\xcf\x1a\xcf\x00\x1a\xcf\xff\x1a" * 20)
w("line", bytes([128, 40]) + bytes([0xFE, 1, 2, 3, 0x55, 0x20, 0x99, 0x87]))
hello = bytes([0x40]) + b"SNK" + bytes([2, 1, 32]) + struct.pack("<I", 7)
ack = bytes([0x41]) + struct.pack("<HI", 1, 5)
nak = bytes([0x42]) + struct.pack("<H", 0)
w("tx-packets", pkts(192, [hello, ack, nak, bytes([0x43, 0, 0, 0, 0]), bytes([0x45]), bytes([0x44, 0])]))
PY
}

seeds_scene() {
    cp scenes/*.scn "$1/"
    python3 - "$1" <<'PY'
import contextlib, io, os, sys
d = sys.argv[1]
sys.path.insert(0, "tools")
import mkscenes  # the same scenes as `mkscenes.py hard`, `random N`, `grid N`
with contextlib.redirect_stdout(io.StringIO()):
    mkscenes.hard_cases(d)
    for r in range(1, 9):
        mkscenes.random_scene(r, os.path.join(d, "random%d.scn" % r))
    for n in (1, 4, 16, 64, 256):
        mkscenes.grid(n, os.path.join(d, "grid%d.scn" % n))
H = "senko 1\n"
L = "lamp L from 0 0 3 to 1 0 3 intensity 100 color 1 0.9 0.8\n"
T = ("polyhedron t color 0.5 0.5 0.5\n  v 0 0 0\n  v 1 0 0\n  v 0 1 0\n  v 0 0 1\n"
     "  f 1 2 3\n  f 1 4 2\n  f 1 3 4\n  f 2 4 3\n")
small = {
    "min": H + "end\n",
    "all": H + "camera eye 1 -3 2 look 0 0 0 fov 50\nexposure 300\ngamma 2.2\nambient 5\n"
           "background 10 20 30\n" + L + "box b min 0 0 0 max 1 1 1 color 0.5 0.6 0.7\n" + T + "end\n",
    "ccw": H + L + T.replace("f 1 2 3", "f 3 2 1") + "end\n",
    "core": "#core 4200\n" + H + L + T * 3 + "end\n",
    "round": H + L + "box b min 0.0004 0 0 max 1 1 1 color 1 1 1\nend\n",
    "numbers": H + "exposure 1e3\nambient .5\ngamma +2E-1\n" + L + "end\n",
    "crlf": (H + L + "box b min 0 0 0 max 1 1 1 color 1 1 1 # c\nend\n").replace("\n", "\r\n"),
}
# the capacity checks that fit in 4 KB: 65 lamps, a face of 65 vertices
small["lamps65"] = H + "".join("lamp l%d from 0 0 3 to 1 0 3 intensity 1\n" % i for i in range(65)) + "end\n"
small["face65"] = (H + L + "polyhedron p color 1 1 1\n" +
                   "".join("  v %d 0 0\n" % i for i in range(65)) +
                   "  f " + " ".join(str(i + 1) for i in range(65)) + "\nend\n")
for k, v in small.items():
    open(os.path.join(d, "small-" + k + ".scn"), "w").write(v)
PY
}

for t in $TARGETS; do
    F=$B/fuzz-$t
    if [ ! -x "$F" ]; then
        echo "fuzz: $F is not built (make BUILD=$B $F needs clang with libFuzzer)"
        fail=$((fail + 1))
        continue
    fi
    W=$B/fuzz-corpus-$t
    S=$B/fuzz-seeds-$t
    C=tests/fuzz/$t
    rm -rf "$S"
    mkdir -p "$W" "$S" "$C"
    seeds_$t "$S"
    opts="-max_len=4096 -timeout=10 -print_final_stats=1 -artifact_prefix=$X/$t-"
    [ "$t" = scene ] && opts="$opts -dict=tests/fuzz/scene.dict"
    log=$B/fuzz-$t.log
    # shellcheck disable=SC2086
    "$F" $opts -max_total_time="$SECS" "$W" "$C" "$S" >"$log" 2>&1
    rc=$?
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    secs=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
    last=$(grep -E "^#[0-9]+[[:space:]].*cov: " "$log" | tail -1)
    cov=$(echo "$last" | sed -n 's/.* cov: \([0-9]*\).*/\1/p')
    ft=$(echo "$last" | sed -n 's/.* ft: \([0-9]*\).*/\1/p')
    corp=$(echo "$last" | sed -n 's/.* corp: \([0-9]*\/[0-9a-zA-Z]*\).*/\1/p')
    inited=$(grep -E "INITED" "$log" | head -1 | sed -n 's/.* cov: \([0-9]*\).*/\1/p')
    echo "fuzz-$t: ${runs:-?} runs in $SECS s (${secs:-?}/s), coverage ${inited:-?} -> ${cov:-?} edges," \
         "${ft:-?} features, corpus ${corp:-?}"
    json="$json${json:+,}
 \"$t\": {\"seconds\": $SECS, \"runs\": ${runs:-0}, \"exec_per_s\": ${secs:-0}, \"cov_start\": ${inited:-0}, \"cov\": ${cov:-0}, \"ft\": ${ft:-0}, \"ok\": $([ "$rc" = 0 ] && echo true || echo false)}"
    if [ "$rc" = 0 ]; then
        pass=$((pass + 1))
    else
        fail=$((fail + 1))
        grep -E "ERROR|SUMMARY|artifact|fuzz_scene:|abort" "$log" | head -8
    fi
    if [ "${FUZZ_COVERAGE:-0}" = 1 ] && make --no-print-directory BUILD="$B" "$F-cov" >/dev/null 2>&1; then
        # line coverage of everything the run saw (llvm-cov), per source file
        rm -f "$B/fuzz-$t.profraw"
        LLVM_PROFILE_FILE="$B/fuzz-$t.profraw" "$F-cov" -runs=0 -max_len=4096 "$W" "$C" "$S" \
            >/dev/null 2>&1
        llvm-profdata merge -o "$B/fuzz-$t.profdata" "$B/fuzz-$t.profraw" 2>/dev/null &&
            llvm-cov report "$F-cov" -instr-profile="$B/fuzz-$t.profdata" 2>/dev/null |
            grep -E "^(host|firmware)/[a-z_]+\.c " |
            awk -v t="$t" '{ printf "fuzz-%s coverage: %-22s lines %s, functions %s, regions %s\n", t, $1, $(NF-3), $(NF-6), $4 }'
    fi
    if [ "${FUZZ_MERGE:-0}" = 1 ] && [ "$rc" = 0 ]; then
        # the seeds go in first, so that only what adds to them is kept;
        # then they go (they are regenerated every run)
        M=$B/fuzz-merge-$t
        rm -rf "$M"
        mkdir -p "$M"
        cp "$S"/* "$M/"
        # (-use_counters=0: an input stays for the edges it adds, not for
        # hitting one more often: a few dozen files instead of hundreds)
        if "$F" -merge=1 -use_counters=0 -max_len=4096 "$M" "$C" "$W" >"$B/fuzz-merge-$t.log" 2>&1; then
            for f in "$S"/*; do rm -f "$M/$(basename "$f")"; done
            rm -rf "$C" && mv "$M" "$C"
            echo "fuzz-$t: merged into $C: $(ls "$C" | wc -l) inputs," \
                 "$(cat "$C"/* 2>/dev/null | wc -c) bytes"
        fi
    fi
done
printf '{%s\n}\n' "$json" >"$B/fuzz.json"
echo "fuzz: $pass passed, $fail failed"
[ "$fail" = 0 ]
