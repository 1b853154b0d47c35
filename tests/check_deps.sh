#!/bin/sh
# check_deps.sh BUILD -- the dependencies run one way (docs/TEAM.md, "The
# architecture"; the table at the top of the Makefile), checked on the
# sources and on the built objects and programs:
#  1. includes: link/ includes only link/; emu/ only emu/, link/ and
#     firmware/hw.h; host/ only host/ and link/ (the include paths already
#     refuse more; this names the file that tries);
#  2. symbols: liblink.a references nothing defined by libfw, libemu or
#     libhost; libemu.a nothing defined by libhost; libhost.a nothing
#     defined by libfw or libemu; and the firmware's only view of the
#     machine is hw.h (check_firmware.sh);
#  3. programs: senko-ref (the oracle) and the other host programs contain
#     no firmware and no machine symbol; senko-emu no host one;
#  4. the checks can fail: senko-emu, which carries the host CPU's firmware,
#     must be seen to contain firmware symbols.
# Prints "check_deps: N passed, M failed".
set -u
B=${1:-build}
pass=0; fail=0
ok() { pass=$((pass+1)); }
bad() { fail=$((fail+1)); echo "check_deps: FAIL: $*" >&2; }
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT

# ---- 1. includes ----------------------------------------------------------
# incl DIR ALLOWED-DIRS...: every #include "X" of DIR/*.[ch] names a file in
# one of ALLOWED-DIRS (a path like firmware/hw.h allows that one file)
incl() {
    d=$1; shift
    badinc=""
    for f in "$d"/*.c "$d"/*.h; do
        [ -f "$f" ] || continue
        for h in $(sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"\([^"]*\)".*/\1/p' "$f"); do
            found=0
            for a in "$@"; do
                case "$a" in
                *.h) [ "$(basename "$a")" = "$h" ] && [ -f "$a" ] && found=1 ;;
                *) [ -f "$a/$h" ] && found=1 ;;
                esac
            done
            [ "$found" = 1 ] || badinc="$badinc $f:$h"
        done
    done
    if [ -n "$badinc" ]; then bad "$d/ includes what it may not:$badinc"; else ok; fi
}
incl link link
incl emu emu link firmware/hw.h
incl host host link

# ---- 2. libraries -----------------------------------------------------------
for l in fw link emu host; do
    [ -f "$B/lib$l.a" ] || { bad "$B/lib$l.a is not built"; echo "check_deps: $pass passed, $fail failed"; exit 1; }
    nm -g --defined-only "$B/lib$l.a" 2>/dev/null | awk 'NF == 3 {print $3}' | sort -u >"$T/def-$l"
    nm -u "$B/lib$l.a" 2>/dev/null | awk 'NF == 2 {print $2}' | sort -u >"$T/und-$l"
done
# uses LIB OTHER...: symbols LIB leaves undefined that OTHER defines
uses() {
    l=$1; shift
    for o in "$@"; do comm -12 "$T/und-$l" "$T/def-$o"; done | sort -u | head -5 | tr '\n' ' '
}
u=$(uses link fw emu host); if [ -n "$u" ]; then bad "link/ uses firmware/, emu/ or host/: $u"; else ok; fi
u=$(uses emu host); if [ -n "$u" ]; then bad "emu/ uses host/: $u"; else ok; fi
u=$(uses host fw emu); if [ -n "$u" ]; then bad "host/ uses firmware/ or emu/: $u"; else ok; fi

# ---- 3. programs ------------------------------------------------------------
# contains PROG LIB: the symbols of LIB defined in PROG (a few)
contains() {
    nm -g --defined-only "$1" 2>/dev/null | awk 'NF == 3 {print $3}' | sort -u | comm -12 - "$T/def-$2" |
        head -5 | tr '\n' ' '
}
for p in senko-ref senko-host senko-cmp senko-obj2scn; do
    if [ ! -x "$B/$p" ]; then bad "$B/$p is not built"; continue; fi
    u=$(contains "$B/$p" fw); if [ -n "$u" ]; then bad "$p links firmware symbols: $u"; else ok; fi
    u=$(contains "$B/$p" emu); if [ -n "$u" ]; then bad "$p links machine symbols: $u"; else ok; fi
done
if [ ! -x "$B/senko-emu" ]; then bad "$B/senko-emu is not built"; else
    u=$(contains "$B/senko-emu" host); if [ -n "$u" ]; then bad "senko-emu links host/ symbols: $u"; else ok; fi
    # ---- 4. the check sees what is there ------------------------------------
    u=$(contains "$B/senko-emu" fw)
    if [ -n "$u" ]; then ok; else bad "no firmware symbol seen in senko-emu: the symbol check is blind"; fi
fi
echo "check_deps: $pass passed, $fail failed"
[ "$fail" = 0 ]
