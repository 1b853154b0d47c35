#!/bin/sh
# check_firmware.sh BUILD -- keeps the firmware honest, on its built objects:
#  1. every undefined symbol is a firmware symbol or a hw_* call of hw.h;
#  2. no object has writable data (.data, .bss): the only mutable state is
#     the machine-state struct in core;
#  3. no floating-point or SIMD register appears in the code;
#  4. no source but fixed.h names __int128 (m68k gcc has none: the rest of
#     the firmware uses fixed.h's 128-bit layer).
# Prints "check_firmware: N passed, M failed".
set -u
B=${1:-build}
pass=0; fail=0
ok() { pass=$((pass+1)); }
bad() { fail=$((fail+1)); echo "check_firmware: FAIL: $*" >&2; }
objs=$(ls "$B"/fw/*.o 2>/dev/null)
[ -n "$objs" ] || { echo "check_firmware: no objects in $B/fw" >&2; echo "0 passed, 1 failed"; exit 1; }
allowed=$(sed -n 's/^[a-z_0-9 ]*[ *]\(hw_[a-z_0-9]*\)(.*/\1/p' firmware/hw.h | sort -u)
defined=$(nm -g --defined-only $objs | awk '{print $3}' | sort -u)
undef=$(nm -u $objs | awk '{print $2}' | sort -u)
for s in $undef; do
    if echo "$defined" | grep -qx "$s" || echo "$allowed" | grep -qx "$s"; then :; else
        bad "firmware references $s, which is neither firmware nor hw.h"; continue; fi
done
[ "$fail" = 0 ] && ok
for o in $objs; do
    w=$(size -A "$o" | awk '$1 ~ /^\.(data|bss)/ && $2 > 0 {print $1}')
    if [ -n "$w" ]; then bad "$o has writable data: $w"; else ok; fi
done
if objdump -d $objs | grep -qE '%[xyz]mm[0-9]|%st\(|\bf(ld|st)[a-z]* '; then
    bad "floating-point or SIMD registers in firmware code"
else ok; fi
w=$(grep -l '__int128' firmware/*.c firmware/*.h | grep -v '^firmware/fixed\.h$')
if [ -n "$w" ]; then bad "__int128 outside fixed.h's 128-bit layer: $w"; else ok; fi
echo "check_firmware: $pass passed, $fail failed"
[ "$fail" = 0 ]
