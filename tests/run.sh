#!/bin/sh
# run.sh -- runs every test binary and end-to-end check, and ends with one
# line summing them all: "N passed, N failed".
# Each cmocka binary reports on stderr; each tests/e2e_*.sh prints its own
# "NAME: N passed, N failed" line.  Only tests whose source is in the tree
# run (a binary left in BUILD by a test since deleted does not), each under
# a timeout (TEST_TIMEOUT seconds, default 900): one that is not built, or
# that runs out of time, counts as failed.
set -u
B=${BUILD:-build}
export BUILD=$B
LOG=$B/test-logs
mkdir -p "$LOG"
total_pass=0; total_fail=0
add() { total_pass=$((total_pass + $1)); total_fail=$((total_fail + $2)); }
# the runs that are not about the CPU use the host one (seconds, not minutes);
# e2e_cpu and test_cpu68k test the 68020 and its equality with the host
export SENKO_CPU=${SENKO_CPU:-host}
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
TO=${TEST_TIMEOUT:-900}
for src in tests/test_*.c; do
    n=$(basename "$src" .c)
    t=$B/san/$n
    if [ ! -x "$t" ]; then
        echo "$n: 0 passed, 1 failed"; echo "---- $n: $t is not built ----"; add 0 1; continue
    fi
    timeout -k 10 "$TO" "$t" >"$LOG/$n.out" 2>"$LOG/$n.err"
    rc=$?
    [ "$rc" = 124 ] && echo "$n: timed out after $TO s" >>"$LOG/$n.err"
    p=$(sed -n 's/^\[  PASSED  \] \([0-9]*\) test.*/\1/p' "$LOG/$n.err" "$LOG/$n.out" | head -1)
    f=$(sed -n 's/^\[  FAILED  \] \([0-9]*\) test.*/\1/p' "$LOG/$n.err" "$LOG/$n.out" | head -1)
    p=${p:-0}; f=${f:-0}
    if [ "$rc" != 0 ] && [ "$f" = 0 ]; then f=1; fi   # crashed or aborted
    echo "$n: $p passed, $f failed"
    [ "$f" != 0 ] && { echo "---- $n ----"; tail -40 "$LOG/$n.err"; tail -20 "$LOG/$n.out"; }
    add "$p" "$f"
done
for e in tests/check_firmware.sh tests/check_deps.sh tests/e2e_*.sh; do
    [ -f "$e" ] || continue
    n=$(basename "$e" .sh)
    timeout -k 10 "$TO" sh "$e" "$B" >"$LOG/$n.out" 2>"$LOG/$n.err"
    rc=$?
    [ "$rc" = 124 ] && echo "$n: timed out after $TO s" >>"$LOG/$n.err"
    line=$(grep -E '[0-9]+ passed, [0-9]+ failed' "$LOG/$n.out" | tail -1)
    p=$(echo "$line" | sed -n 's/.*\b\([0-9][0-9]*\) passed.*/\1/p'); p=${p:-0}
    f=$(echo "$line" | sed -n 's/.* \([0-9][0-9]*\) failed.*/\1/p'); f=${f:-0}
    if [ "$rc" != 0 ] && [ "$f" = 0 ]; then f=1; fi
    echo "$n: $p passed, $f failed"
    [ "$f" != 0 ] && { echo "---- $n ----"; tail -40 "$LOG/$n.err"; tail -20 "$LOG/$n.out"; }
    add "$p" "$f"
done
echo "$total_pass passed, $total_fail failed"
[ "$total_fail" = 0 ] && [ "$total_pass" -gt 0 ]
