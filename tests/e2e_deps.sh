#!/bin/sh
# e2e_deps.sh -- tools/deps.sh, the set-up `make test` and `make demo` run
# first (and `deps.sh build`, which a plain `make` runs): with everything
# present it is silent and succeeds; not as root with a package missing it
# prints the exact apt-get line and fails, installing nothing, and a plain
# make stops there before compiling.  Prints "e2e_deps: N passed, M
# failed" last.
set -u
pass=0; fail=0
ok() { pass=$((pass+1)); }
bad() { fail=$((fail+1)); echo "e2e_deps: FAIL: $*" >&2; }
T=$(mktemp -d); trap 'rm -rf "$T"' EXIT
if sh tools/deps.sh >"$T/out" 2>"$T/err"; then ok; else bad "deps.sh failed with every package present: $(cat "$T/err")"; fi
[ -s "$T/out" ] || [ -s "$T/err" ] && bad "deps.sh spoke with nothing to do" || ok
if [ "$(id -u)" = 0 ] && command -v runuser >/dev/null; then
    cp tools/deps.sh "$T/deps.sh"; chmod 755 "$T" "$T/deps.sh"
    SENKO_PKGS="libpng-dev senko-no-such-package" runuser -u nobody -- sh "$T/deps.sh" >"$T/out" 2>"$T/err"
    rc=$?
    [ "$rc" != 0 ] && ok || bad "not root, a package missing: exit 0"
    grep -q "apt-get update && apt-get install -y --no-install-recommends senko-no-such-package" "$T/err" && ok \
        || bad "not root: no exact apt-get line ($(cat "$T/err"))"
    grep -q "libpng-dev" "$T/err" && bad "not root: names an installed package" || ok
    # a plain make on such a machine: the apt-get line, not a compiler error
    mkdir -p "$T/b"; chmod 777 "$T/b"
    SENKO_PKGS="libpng-dev senko-no-such-package" runuser -u nobody -- make -C "$PWD" BUILD="$T/b/build" \
        >"$T/out" 2>"$T/err"
    rc=$?
    [ "$rc" != 0 ] && ok || bad "plain make, a package missing: exit 0"
    grep -q "apt-get install -y --no-install-recommends senko-no-such-package" "$T/err" && ok \
        || bad "plain make: no apt-get line ($(tail -3 "$T/err"))"
    [ -e "$T/b/build" ] && bad "plain make compiled something with a package missing" || ok
else
    echo "e2e_deps: (not root: the non-root path is what runs here)" >&2
    SENKO_PKGS="senko-no-such-package" sh tools/deps.sh >"$T/out" 2>"$T/err" && bad "missing package: exit 0" || ok
fi
# the build-only list (plain make) is present here too, silently
if sh tools/deps.sh build >"$T/out" 2>"$T/err"; then ok; else bad "deps.sh build failed: $(cat "$T/err")"; fi
[ -s "$T/out" ] || [ -s "$T/err" ] && bad "deps.sh build spoke with nothing to do" || ok
echo "e2e_deps: $pass passed, $fail failed"
[ "$fail" = 0 ]
