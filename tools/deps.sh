#!/bin/sh
# deps.sh [build] -- make sure the Debian packages senko builds and tests
# with are installed (with "build": only those a plain `make` needs).  As
# root it installs what is missing; otherwise it prints the exact apt-get
# line and fails.  (SENKO_PKGS overrides the list, for tests.)  Without
# dpkg (not Debian) it says nothing and succeeds: the compiler will tell.
set -u
if [ "${1:-}" = build ]; then
    PKGS=${SENKO_PKGS:-"build-essential pkg-config libpng-dev libusb-1.0-0-dev libsdl2-dev libfec-dev libunicorn-dev gcc-m68k-linux-gnu binutils-m68k-linux-gnu python3"}
else
    PKGS=${SENKO_PKGS:-"build-essential pkg-config libcmocka-dev libpng-dev libusb-1.0-0-dev libsdl2-dev libfec-dev libunicorn-dev gcc-m68k-linux-gnu binutils-m68k-linux-gnu clang libclang-rt-14-dev xvfb xauth x11-apps valgrind procps python3"}
fi
command -v dpkg-query >/dev/null 2>&1 || exit 0
missing=""
for p in $PKGS; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
line="apt-get install -y --no-install-recommends$missing"
if [ "$(id -u)" != 0 ]; then
    echo "senko: missing Debian packages:$missing" >&2
    echo "senko: as root, run: apt-get update && $line" >&2
    exit 1
fi
echo "senko: installing$missing" >&2
export DEBIAN_FRONTEND=noninteractive
apt-get update -q >&2 || exit 1
apt-get install -y -q --no-install-recommends $missing >&2 || exit 1
