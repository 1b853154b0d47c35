#!/bin/sh
# check_firmware.sh BUILD -- keeps the firmware honest, on its built objects:
#  1. every undefined symbol is a firmware symbol or a hw_* call of hw.h;
#  2. no object has writable data (.data, .bss): the only mutable state is
#     the machine-state struct in core;
#  3. no floating-point or SIMD register appears in the code;
#  4. no source but fixed.h names __int128 (m68k gcc has none: the rest of
#     the firmware uses fixed.h's 128-bit layer);
# and on the 68020 image (BUILD/senko-fw.elf):
#  5. no floating-point routine is linked in (the objects are soft-float, so
#     any float or double arithmetic would pull libgcc's __addsf3 and kin);
#  6. the objects of firmware/*.c reference only firmware symbols, hw_*
#     and the helpers the board layer and libgcc give (memcpy, memset, the
#     64-bit division, shifts and multiply);
#  7. the image has no writable data (.data, .bss all empty), starts with
#     its reset vectors at 0, and ends with __image_end;
#  8. no firmware function is over 100 lines (tools/funclen.py; issue 12);
#  9. everything the 68020 image holds -- its vectors, resident code and
#     tables and every overlay on the drum -- is at most the 49,152 words of
#     core (SPEC: every byte lives in core; the overlays only decide which
#     part is in core at a time).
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
w=$(grep -nE '__int128' firmware/*.c firmware/*.h | grep -vE '^[^:]+:[0-9]+:[[:space:]]*(/?\*|//)' |
    grep -v '^firmware/fixed\.h:' | cut -d: -f1 | sort -u)
if [ -n "$w" ]; then bad "__int128 outside fixed.h's 128-bit layer: $w"; else ok; fi
E=$B/senko-fw.elf
NM68=${M68K_NM:-m68k-linux-gnu-nm}
if [ ! -f "$E" ]; then
    bad "$E is not built"
else
    f=$($NM68 "$E" | awk '{print $NF}' | grep -E '^__(add|sub|mul|div|neg|cmp|eq|ne|lt|le|gt|ge|unord|fix|fixuns|float|floatun|extend|trunc|pow|powi)[a-z]*[sdtx]f[0-9]?$' | head -3)
    if [ -n "$f" ]; then bad "floating-point routines in the 68020 image: $f"; else ok; fi
    libs='^(memcpy|memset|__(u?divdi3|u?moddi3|muldi3|ashldi3|lshrdi3|ashrdi3|clzdi2|clzsi2|mulsi3|u?divsi3|u?modsi3))$'
    u=$(for o in "$B"/m68k/*.o; do case "$o" in */crt0.o|*/hw68k.o|*/mem68k.o|*/p128.o) continue;; esac
        $NM68 -u "$o" | awk '{print $2}'; done | sort -u)
    d=$(for o in "$B"/m68k/*.o; do $NM68 -g --defined-only "$o" | awk '{print $3}'; done | sort -u)
    badsym=""
    for s in $u; do
        echo "$d" | grep -qx "$s" || echo "$allowed" | grep -qx "$s" || echo "$s" | grep -qE "$libs" ||
            badsym="$badsym $s"
    done
    if [ -n "$badsym" ]; then bad "68020 objects reference$badsym"; else ok; fi
    w=$(${M68K_SIZE:-m68k-linux-gnu-size} -A "$E" | awk '$1 ~ /^\.(data|bss)/ && $2 > 0 {print $1}')
    if [ -n "$w" ]; then bad "the 68020 image has writable data: $w"; else ok; fi
    v=$($NM68 "$E" | awk '$3 == "__image_end" || $3 == "_start" {print $3}' | sort | tr '\n' ' ')
    vec=$(${M68K_READELF:-m68k-linux-gnu-readelf} -SW "$E" | sed -n 's/.*\] \.vectors *PROGBITS *\([0-9a-f]*\) .*/\1/p')
    if [ "$v" = "__image_end _start " ] && [ "$vec" = 00000000 ]; then ok; else
        bad "the image's layout: symbols '$v', vectors at '$vec'"; fi
    pw=$(${M68K_SIZE:-m68k-linux-gnu-size} -A "$E" |
        awk '$1 ~ /^\.(vectors|text|rodata|data|bss|ovl_)/ {s += $2} END {print int((s + 1) / 2)}')
    if [ "${pw:-0}" -gt 0 ] && [ "$pw" -le 49152 ]; then ok; else
        bad "the 68020 image holds $pw words (vectors, code, tables, every overlay): more than the 49,152 of core"; fi
fi
# issue 12: the firmware's functions show their steps -- none over 100 lines (tools/funclen.py),
# and the count is seen to work (the longest function it finds is over 40 lines)
long=$(python3 tools/funclen.py --over 100 firmware/*.c firmware/m68k/*.c) && ok || bad "functions over 100 lines: $long"
top=$(python3 tools/funclen.py -n 1 firmware/*.c | awk '{print $1}')
[ "${top:-0}" -gt 40 ] && ok || bad "tools/funclen.py found no function over 40 lines (blind?)"
echo "check_firmware: $pass passed, $fail failed"
[ "$fail" = 0 ]
