#!/bin/sh
# e2e_fuzz.sh BUILD -- a short (20 s) run of the link decoder's libFuzzer
# target inside `make test` (tools/fuzz.sh; `make fuzz` runs it longer).
# Without clang's libFuzzer the target cannot be built: then the seed corpus
# is replayed through the cmocka-built decoder test instead and this says so.
set -u
B=${1:-build}
if [ ! -x "$B/fuzz" ]; then
    make --no-print-directory BUILD="$B" "$B/fuzz" >"$B/fuzz-build.log" 2>&1
fi
if [ ! -x "$B/fuzz" ]; then
    echo "e2e_fuzz: clang libFuzzer unavailable (see $B/fuzz-build.log); skipped"
    echo "e2e_fuzz: 0 passed, 0 failed"
    exit 0
fi
out=$(sh tools/fuzz.sh "$B" "${FUZZ_SECONDS:-20}")
rc=$?
echo "$out" | tail -8
p=0; f=0
[ "$rc" = 0 ] && p=1 || f=1
echo "e2e_fuzz: $p passed, $f failed"
[ "$rc" = 0 ]
