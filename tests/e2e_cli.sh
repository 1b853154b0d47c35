#!/bin/sh
# e2e_cli.sh BUILD -- senko-emu's command line, per SPEC: usage errors exit
# 1 with a message on stderr and nothing on stdout; --help and --version;
# unreadable scene or probe files; core too small and stack too small are
# machine faults (3) that write no picture; a good run writes a whole
# 512x512 picture and --stats JSON with the SPEC's fields; standard output
# carries only results; an exit-3 run's --stats names the peak and the failed
# request.  Both programs' --link SPECs (one parser: malformed is exit 1 at
# once; TCP ports bounded, never wrapped), --line-noise fields, and
# senko-host's --stats to an unwritable path.
# Prints "e2e_cli: N passed, M failed" last.
set -u
B=${1:-build}
EMU=$B/senko-emu
T=$(mktemp -d /tmp/e2e_cli.XXXXXX)
trap 'rm -rf "$T"' EXIT
pass=0; fail=0
ok() { pass=$((pass+1)); }
bad() { fail=$((fail+1)); echo "e2e_cli: FAIL: $*" >&2; }

# run ARGS...: sets rc, out (stdout file), err (stderr file)
run() { "$EMU" "$@" >"$T/out" 2>"$T/err"; rc=$?; }
# expect CODE DESCRIPTION ARGS...
expect() {
    want=$1; what=$2; shift 2
    run "$@"
    if [ "$rc" = "$want" ]; then ok; else bad "$what: exit $rc, wanted $want ($(head -c 300 "$T/err"))"; fi
}
usage() { # usage DESCRIPTION ARGS...: exit 1, a message, empty stdout
    what=$1; shift
    expect 1 "$what" "$@"
    [ -s "$T/err" ] && ok || bad "$what: no message on stderr"
    [ -s "$T/out" ] && bad "$what: stdout not empty" || ok
}

if [ ! -x "$EMU" ]; then
    echo "e2e_cli: $EMU not built" >&2
    echo "e2e_cli: 0 passed, 1 failed"; exit 1
fi
S=scenes/fig7a.scn
printf 'senko 1\nbox b min 0 0 0 max 1 1 1 color 0.5 0.5 0.5\n' >"$T/nolamp.scn"

# --- help and version ----------------------------------------------------------
expect 0 "--help" --help
grep -q "usage: senko-emu SCENE" "$T/out" && ok || bad "--help: no usage on stdout"
grep -q -- "--core-words" "$T/out" && ok || bad "--help: options not listed"
expect 0 "--version" --version
grep -q "^senko-emu " "$T/out" && ok || bad "--version: no version on stdout"

# --- usage errors -----------------------------------------------------------------
usage "no arguments"
usage "unknown option" "$S" --frobnicate
usage "two scenes" "$S" "$S"
usage "-o without a value" "$S" -o
usage "-o with a bad extension" "$S" -o "$T/x.jpg"
usage "--shading bogus" "$S" --shading bogus
usage "--core-words not a number" "$S" --core-words lots
usage "--core-words negative" "$S" --core-words -5
grep -q "core-words -5: must be 1 to 65536" "$T/err" && ok || bad "--core-words -5: says $(head -c 200 "$T/err")"
grep -q "not a number" "$T/err" && bad "--core-words -5: called not a number" || ok
usage "--stack-words negative" "$S" --stack-words -64
grep -q "must be" "$T/err" && ok || bad "--stack-words -64: says $(head -c 200 "$T/err")"
usage "--core-words -x" "$S" --core-words -x
grep -q "not a number" "$T/err" && ok || bad "--core-words -x: says $(head -c 200 "$T/err")"
usage "--core-words 0" "$S" --core-words 0
usage "--core-words too big" "$S" --core-words 65537
usage "--core-words trailing junk" "$S" --core-words 4096k
usage "--stack-words too small" "$S" --stack-words 10
usage "--stack-words not a number" "$S" --stack-words 1e3
usage "--baud not a number" "$S" --baud fast
usage "--baud 0" "$S" --baud 0
# --line-noise: every field once, none empty (before: ber=1e-2,, and a second seed= passed)
for n in "ber=1e-2,," "ber=1e-2,,seed=3" ",ber=1e-3" "ber=1e-3,seed=1,seed=2" \
         "ber=1e-3,drop=1e-4,ber=1e-3" "seed=4" "ber=0.6" "ber=1e-3,seed=" "ber=1e-3,seed=-1" \
         "ber=nan" "ber=1e-3,color=red"; do
    usage "--line-noise $n" "$S" --link tcp:127.0.0.1:0 --line-noise "$n"
done
usage "--line-noise: a repeated key is named" "$S" --link tcp:127.0.0.1:0 --line-noise ber=1e-3,seed=1,seed=2
grep -q "seed= given twice" "$T/err" && ok || bad "--line-noise seed twice: says $(head -c 200 "$T/err")"
usage "--line-noise: an empty field is named" "$S" --link tcp:127.0.0.1:0 --line-noise ber=1e-2,,
grep -q "an empty field" "$T/err" && ok || bad "--line-noise ber=1e-2,,: says $(head -c 200 "$T/err")"
usage "--stats without a value" "$S" --stats
usage "--max-events 0" "$S" --max-events 0
usage "--help=x" --help=x
[ -e "$T/x.jpg" ] && bad "a usage error wrote a file" || ok

# --- files that cannot be read ------------------------------------------------------
expect 2 "missing scene file" "$T/none.scn" -o "$T/none.png"
grep -q "none.scn" "$T/err" && ok || bad "missing scene: message does not name the file"
[ -e "$T/none.png" ] && bad "missing scene: a picture was written" || ok
expect 2 "missing probe file" "$S" --probe "$T/none.txt"
grep -q "none.txt" "$T/err" && ok || bad "missing probe file: message does not name it"
expect 2 "a directory as scene" "$T"
expect 2 "an endless scene" /dev/zero
grep -q "longer than" "$T/err" && ok || bad "/dev/zero: no 'longer than' message"

# --- the machine's limits --------------------------------------------------------------
expect 3 "core smaller than the stack" "$S" --core-words 2000 -o "$T/small.png"
grep -q "core exhausted" "$T/err" && ok || bad "core 2000: no 'core exhausted' message"
[ -e "$T/small.png" ] && bad "core 2000: a picture was written" || ok
expect 3 "core too small for the scene" "$S" --core-words 4400 --stack-words 4096 -o "$T/small.png"
grep -q "core exhausted" "$T/err" && ok || bad "core 4400: no 'core exhausted' message"
[ -e "$T/small.png" ] && bad "core 4400: a picture was written" || ok
expect 3 "stack too small" "$S" --stack-words 256 -o "$T/small.png" --stats "$T/small.json"
grep -q "stack overflow" "$T/err" && ok || bad "stack 256: no 'stack overflow' message"
[ -e "$T/small.png" ] && bad "stack 256: a picture was written" || ok
# the measurements of a failed run are still written, and say why it failed
if python3 - "$T/small.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
assert s["exit_code"] == 3, s["exit_code"]
assert "stack overflow" in s["fault"], s["fault"]
assert s["stack_words_peak"] == s["stack_words_limit"] == 256
PY
then ok; else bad "stack 256: --stats of the failed run"; fi

# --stats of a run that ran out of core: the high-water mark it died at and the request that
# did not fit (before: core_words_peak was the stack alone and heap_words_peak 0)
# a core that holds the stack (and on the 68020 the image) and 904 words of heap: the scene
# starts to load, then runs out (the CPU from SENKO_CPU, as every run here)
"$EMU" "$S" --max-insns 1000 --stats "$T/cpu.json" >/dev/null 2>&1
CW=$(python3 -c 'import json, sys; s = json.load(open(sys.argv[1]))
print(s["image_words"] + 2048 + 904 if s["cpu"] == "m68020" else 4096 + 904)' "$T/cpu.json" 2>/dev/null)
expect 3 "core exhausted, with --stats" "$S" --core-words "${CW:-5000}" --stats "$T/ex.json"
if python3 - "$T/ex.json" "$T/err" <<'PY'
import json, re, sys
s = json.load(open(sys.argv[1]))
msg = open(sys.argv[2]).read()
m = re.search(r"core exhausted: .* needs (\d+) words, (\d+) available", msg)
assert m, msg
assert s["exit_code"] == 3, s["exit_code"]
assert s["heap_words_peak"] > 0, s
assert s["core_words_peak"] == s["stack_words_peak"] + s["heap_words_peak"] + (s["image_words"] if s["cpu"] == "m68020" else 0), s
assert s["core_need_words"] == int(m.group(1)), (s["core_need_words"], m.group(1))
assert s["core_free_words"] == int(m.group(2)), (s["core_free_words"], m.group(2))
assert s["core_need_words"] > s["core_free_words"], s
# what was in use when the request failed is at most the high-water mark (the firmware frees by
# lifetime, so the peak may lie earlier), and the free words are what the limit leaves of it
assert s["heap_words_limit"] - s["core_free_words"] <= s["heap_words_peak"], s
assert s["core_free_words"] < s["heap_words_limit"], s
assert s["core_scene_words"] > 0 and s["core_scene_words"] <= s["heap_words_peak"], s
PY
then ok; else bad "core exhausted: --stats does not report the peak and the failed request"; fi
expect 0 "a run that fits reports no failed request" "$S" --stats "$T/fit.json"
grep -q '"core_need_words": 0,' "$T/fit.json" && ok || bad "a good run: core_need_words not 0"

expect 3 "event limit" "$S" --max-events 1000 -o "$T/small.png"
grep -q "event limit reached" "$T/err" && ok || bad "--max-events: no 'event limit' message"
[ -e "$T/small.png" ] && bad "--max-events: a picture was written" || ok

# --- a good run -------------------------------------------------------------------------
expect 0 "render fig7a" "$S" -o "$T/a.png" --stats "$T/a.json"
[ -s "$T/out" ] && bad "render: stdout not empty" || ok
if [ -s "$T/a.png" ] && python3 - "$T/a.png" <<'PY'
import struct, sys
d = open(sys.argv[1], 'rb').read()
assert d[:8] == b'\x89PNG\r\n\x1a\n'
w, h = struct.unpack('>II', d[16:24])
assert (w, h) == (512, 512), (w, h)
PY
then ok; else bad "render: no 512x512 PNG"; fi
ls "$T" | grep -q tmp && bad "render: a temporary file was left" || ok
expect 0 "render fig7a to PPM" "$S" -o "$T/a.ppm"
[ "$(head -c 15 "$T/a.ppm" | tr '\n' ' ')" = "P6 512 512 255 " ] && ok || bad "render: no P6 512x512 PPM"
[ "$(wc -c <"$T/a.ppm")" = 786447 ] && ok || bad "render: PPM of the wrong size"

expect 0 "--stats -" "$S" --stats -
if python3 - "$T/out" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
need = ("core_words_limit core_words_peak stack_words_peak render_ms pass1_ms pass2_ms "
        "objects faces lamps pixels_lit pixels_penumbra pixels_umbra fb_reads fb_writes "
        "shading stack_words_limit heap_words_peak read_ms prepare_ms events").split()
miss = [k for k in need if k not in s]
assert not miss, miss
assert s["core_words_limit"] == 49152
assert s["shading"] == "exact"
assert 0 < s["stack_words_peak"] <= s["stack_words_limit"]
assert s["core_words_peak"] == s["stack_words_peak"] + s["heap_words_peak"] + (s["image_words"] if s["cpu"] == "m68020" else 0)
assert s["core_words_peak"] <= s["core_words_limit"]
assert s["fb_writes"] >= 512 * 512
PY
then ok; else bad "--stats -: stdout is not the JSON with the SPEC's fields"; fi
expect 0 "--stats= and --shading paper" "$S" --shading=paper --stats="$T/p.json"
grep -q '"shading": "paper"' "$T/p.json" && ok || bad "--shading paper: not in stats"

# the same run twice: the same picture and the same event count (deterministic)
expect 0 "render again" "$S" -o "$T/b.png" --stats "$T/b.json"
cmp -s "$T/a.png" "$T/b.png" && ok || bad "two runs gave different pictures"
[ "$(grep '"events"' "$T/a.json")" = "$(grep '"events"' "$T/b.json")" ] && ok \
    || bad "two runs counted different events"

# --- probe mode: numbers on stdout, one a line ---------------------------------------------
printf '0 0 0 0 0 1\n0.5 0.5 0 0 0 1\n' >"$T/probe.txt"
expect 0 "--probe" "$S" --probe "$T/probe.txt"
[ "$(grep -cE '^-?[0-9.]+([eE][-+]?[0-9]+)?$' "$T/out")" = 2 ] && ok \
    || bad "--probe: stdout is not two numbers ($(head -c 200 "$T/out"))"

# --- bad scene: exit 2, no picture -------------------------------------------------------------
printf 'senko 9\n' >"$T/bad.scn"
expect 2 "bad scene" "$T/bad.scn" -o "$T/bad.png"
[ -e "$T/bad.png" ] && bad "bad scene: a picture was written" || ok
[ -s "$T/err" ] && ok || bad "bad scene: no message"

# --- the link's wait for a host is bounded ------------------------------------------------------
usage "--link-timeout not a number" "$S" --link unix:"$T/l.sock" --link-timeout soon
usage "--link-timeout negative" "$S" --link unix:"$T/l.sock" --link-timeout -1
t0=$(date +%s)
expect 4 "--link-timeout 1 with no host" "$S" --link unix:"$T/l.sock" --link-timeout 1
t1=$(date +%s)
[ $((t1 - t0)) -le 10 ] && ok || bad "--link-timeout 1: took $((t1 - t0)) s"
grep -q "no host attached within 1 s" "$T/err" && ok || bad "--link-timeout: message ($(head -c 200 "$T/err"))"

# --- link SPECs: one parser for both programs; a malformed SPEC is a usage error at once ---------
# (before the fix: senko-emu exited 4, senko-host waited its 10 s attach time-out, and TCP ports
# wrapped: 99999 listened on 34463, 65536 on an ephemeral port, 4294967297 on port 1)
HOST=$B/senko-host
# spec_usage PROGRAM SPEC WANT: exit 1 within 3 s, WANT in the message, nothing on stdout
spec_usage() {
    prog=$1; spec=$2; want=$3
    rm -f "$T/spec.png"
    t0=$(date +%s)
    if [ "$prog" = emu ]; then
        timeout 20 "$EMU" "$S" --link "$spec" -o "$T/spec.png" >"$T/out" 2>"$T/err"; rc=$?
    else
        timeout 20 "$HOST" --link "$spec" -o "$T/spec.png" >"$T/out" 2>"$T/err"; rc=$?
    fi
    dt=$(($(date +%s) - t0))
    [ "$rc" = 1 ] && ok || bad "$prog --link $spec: exit $rc, wanted 1 ($(head -c 300 "$T/err"))"
    [ "$dt" -le 3 ] && ok || bad "$prog --link $spec: took $dt s, wanted at once"
    grep -qF -- "$want" "$T/err" && ok || bad "$prog --link $spec: message lacks '$want' ($(head -c 300 "$T/err"))"
    [ -s "$T/out" ] && bad "$prog --link $spec: stdout not empty" || ok
    [ -e "$T/spec.png" ] && bad "$prog --link $spec: a picture was written" || ok
}
if [ -x "$HOST" ]; then
    for prog in emu host; do
        for p in 65536 99999 4294967297 18446744073709551617; do
            spec_usage $prog "tcp:127.0.0.1:$p" "PORT out of range"
        done
        spec_usage $prog garbage "unknown link; expected"
        spec_usage $prog garbage "tcp:ADDR:PORT, unix:PATH"
        spec_usage $prog tcp:127.0.0.1:abc "PORT is not a number; expected tcp:ADDR:PORT"
        spec_usage $prog tcp "expected tcp:ADDR:PORT"
        spec_usage $prog tcp: "expected tcp:ADDR:PORT"
        spec_usage $prog unix: "expected unix:PATH"
        spec_usage $prog tty:/dev/ttyS0@12345 "BAUD is not a standard rate"
        spec_usage $prog usb:zzzz:1 "usb"
    done
    spec_usage emu "tcp:127.0.0.1:-1" "PORT is not a number"
    spec_usage emu "pty:/dev/pts/0" "--link pty"
    spec_usage emu usb "cannot serve USB"
    spec_usage host "tcp:127.0.0.1:0" "PORT out of range (PORT 1 to 65535)"
    spec_usage host pty "pty:/dev/pts/N"
    spec_usage host stdio "senko-host ... -- senko-emu SCENE --link stdio"
    # the bounds themselves: 65535 is a port, tcp:...:0 serves on any free one
    run "$S" --link tcp:127.0.0.1:0 --link-timeout 1
    [ "$rc" = 4 ] && ok || bad "serve tcp:127.0.0.1:0: exit $rc, wanted 4 (no host within 1 s)"
    grep -Eq "listening on tcp:127.0.0.1:[1-9][0-9]*" "$T/err" && ok || bad "tcp port 0: no port chosen ($(head -c 200 "$T/err"))"
    run "$S" --link tcp:127.0.0.1:65535 --link-timeout 1
    if grep -q "listening on tcp:127.0.0.1:65535" "$T/err" || grep -q "in use" "$T/err"; then ok
    else bad "tcp:127.0.0.1:65535: did not listen on 65535 ($(head -c 200 "$T/err"))"; fi
    # senko-host --stats to a path it cannot write: a usage error at once (before: exit 0, no
    # figures), or, when only the write itself fails, exit 1 after the run
    for p in "$T/no/such/dir/s.json" "$T" /etc/passwd/s.json; do
        rm -f "$T/h.ppm"
        timeout 30 "$HOST" --stats "$p" -o "$T/h.ppm" -- "$EMU" "$S" --link stdio >"$T/out" 2>"$T/err"
        rc=$?
        [ "$rc" = 1 ] && ok || bad "host --stats $p: exit $rc, wanted 1"
        grep -q -- "--stats $p: " "$T/err" && ok || bad "host --stats $p: no message ($(head -c 200 "$T/err"))"
        [ -e "$T/h.ppm" ] && bad "host --stats $p: the run went ahead" || ok
    done
    if [ -d /proc/self ]; then
        timeout 30 "$HOST" --stats /proc/s.json -o "$T/h.ppm" -- "$EMU" "$S" --link stdio >"$T/out" 2>"$T/err"
        rc=$?
        [ "$rc" = 1 ] && ok || bad "host --stats /proc/s.json: exit $rc, wanted 1"
        grep -q "cannot write" "$T/err" && ok || bad "host --stats /proc/s.json: no message"
    fi
    timeout 30 "$HOST" --stats "$T/h.json" -o "$T/h.ppm" -- "$EMU" "$S" --link stdio >"$T/out" 2>"$T/err"
    rc=$?
    [ "$rc" = 0 ] && ok || bad "host --stats FILE: exit $rc"
    python3 -c 'import json,sys; s = json.load(open(sys.argv[1])); assert s["ok"] and s["frames"] == 1' \
        "$T/h.json" && ok || bad "host --stats FILE: not the JSON of a good run"
else
    bad "$HOST not built: the link SPEC checks did not run"
fi

# --- outputs that are not regular files (/dev/null, a FIFO) are written, not replaced ------------
for kind in stats picture; do
    f="$T/out-$kind.png"; rm -f "$f"; mkfifo "$f"
    (timeout 20 cat "$f" >"$f.got" 2>/dev/null &) </dev/null >/dev/null 2>&1
    if [ $kind = stats ]; then expect 0 "--stats to a FIFO" "$S" --stats "$f"
    else expect 0 "-o to a FIFO" "$S" -o "$f"; fi
    sleep 1
    [ -p "$f" ] && ok || bad "$kind to a FIFO: the FIFO was replaced by a file"
    [ -s "$f.got" ] && ok || bad "$kind to a FIFO: its reader got nothing"
done

echo "e2e_cli: $pass passed, $fail failed"
[ "$fail" = 0 ]
