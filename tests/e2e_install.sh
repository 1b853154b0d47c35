#!/bin/sh
# e2e_install.sh BUILD -- make install / uninstall / install-udev into a
# staging DESTDIR: every program, man page (and the 68020 image when the
# build has one) lands under PREFIX; each man page renders with no warning
# from man -l (and groff -ww); the installed senko-emu runs; uninstall
# removes everything it put there; the udev rule goes in only with
# install-udev, and it is the rule docs/usb.md gives.
# Prints "e2e_install: N passed, M failed" last.
set -u
B=${1:-build}
T=$(mktemp -d "${TMPDIR:-/tmp}/e2e_install.XXXXXX")
trap 'rm -rf "$T"' EXIT
pass=0; fail=0
ok() { pass=$((pass+1)); }
bad() { fail=$((fail+1)); echo "e2e_install: FAIL: $*" >&2; }
D=$T/stage
P=/opt/senko-test
M="make --no-print-directory BUILD=$B SENKO_NO_DEPS=1 PREFIX=$P DESTDIR=$D"

$M install >"$T/out" 2>&1 && ok || bad "make install: $(tail -5 "$T/out")"
for p in senko-emu senko-host senko-obj2scn senko-ref senko-cmp; do
    [ -x "$D$P/bin/$p" ] && ok || bad "no $P/bin/$p"
done
for m in man1/senko-emu.1 man1/senko-host.1 man1/senko-obj2scn.1 man5/senko-scene.5; do
    f=$D$P/share/man/$m
    if [ ! -f "$f" ]; then bad "no $P/share/man/$m"; continue; fi
    ok
    if command -v man >/dev/null 2>&1; then
        MANWIDTH=80 man --warnings -l "$f" >"$T/page" 2>"$T/warn"
        [ -s "$T/warn" ] && bad "man -l $m warns: $(head -3 "$T/warn")" || ok
        grep -q "NAME" "$T/page" && ok || bad "man -l $m: nothing rendered"
    fi
    if command -v groff >/dev/null 2>&1; then
        groff -ww -z -man -Tutf8 "$f" 2>"$T/warn"
        [ -s "$T/warn" ] && bad "groff -ww $m warns: $(head -3 "$T/warn")" || ok
    fi
done
cmp -s "$B/senko-fw.elf" "$D$P/lib/senko/senko-fw.elf" && ok || bad "the 68020 image is not in $P/lib/senko"
# the installed senko-emu finds the installed image (../lib/senko from bin/)
"$D$P/bin/senko-emu" scenes/fig7a.scn --cpu m68020 --max-insns 2000000 --stats "$T/i.json" 2>"$T/err"
grep -q "\"image\": \"$D$P/bin/../lib/senko/senko-fw.elf\"" "$T/i.json" &&
    grep -q "instruction limit reached" "$T/err" && ok ||
    bad "the installed senko-emu does not run the installed image: $(tail -1 "$T/err")"
[ -e "$D$P/lib/udev" ] && bad "make install put a udev rule in without install-udev" || ok
"$D$P/bin/senko-emu" scenes/fig7a.scn -o "$T/a.ppm" 2>"$T/err" && ok || bad "installed senko-emu: $(cat "$T/err")"
"$D$P/bin/senko-obj2scn" --version >/dev/null && ok || bad "installed senko-obj2scn does not run"

$M install-udev >"$T/out" 2>&1 && ok || bad "make install-udev: $(tail -3 "$T/out")"
R=$D$P/lib/udev/rules.d/70-senko.rules
[ -f "$R" ] && ok || bad "no $P/lib/udev/rules.d/70-senko.rules"
rule=$(grep '^SUBSYSTEM' "$R")
grep -qF "    $rule" docs/usb.md && ok || bad "the installed rule is not docs/usb.md's: $rule"

$M uninstall >"$T/out" 2>&1 && ok || bad "make uninstall: $(tail -3 "$T/out")"
left=$(find "$D" -type f | sed "s|^$D||")
[ -z "$left" ] && ok || bad "uninstall left: $left"

echo "e2e_install: $pass passed, $fail failed"
[ "$fail" = 0 ]
