#!/bin/sh
# e2e_fuzz.sh BUILD -- the libFuzzer targets inside `make test`: each replays
# its committed corpus (tests/fuzz/TARGET/) and its seeds, then fuzzes on for
# the rest of FUZZ_SECONDS (default 10 s each: the link decoder and the scene
# reader; tools/fuzz.sh; `make fuzz` runs them 600 s each).  Without clang's
# libFuzzer the targets cannot be built: then this says so and fails (clang
# is one of the test packages, tools/deps.sh).
set -u
B=${1:-build}
for t in proto scene; do   # (make: a target older than its sources is rebuilt)
    make --no-print-directory BUILD="$B" "$B/fuzz-$t" >"$B/fuzz-build-$t.log" 2>&1
done
if [ ! -x "$B/fuzz-proto" ] && [ ! -x "$B/fuzz-scene" ]; then
    echo "e2e_fuzz: clang libFuzzer unavailable (see $B/fuzz-build-*.log): the targets could not be built"
    echo "e2e_fuzz: 0 passed, 1 failed"
    exit 1
fi
out=$(sh tools/fuzz.sh "$B" "${FUZZ_SECONDS:-10}" proto scene)
rc=$?
echo "$out" | grep -v "^fuzz: [0-9]* passed"
p=$(echo "$out" | sed -n 's/^fuzz: \([0-9]*\) passed, \([0-9]*\) failed/\1/p')
f=$(echo "$out" | sed -n 's/^fuzz: \([0-9]*\) passed, \([0-9]*\) failed/\2/p')
echo "e2e_fuzz: ${p:-0} passed, ${f:-1} failed"
[ "$rc" = 0 ]
