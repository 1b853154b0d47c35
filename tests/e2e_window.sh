#!/bin/sh
# e2e_window.sh BUILD -- senko-host --window on a real X server (Xvfb, unix
# socket only): the window shows scan lines while they arrive, and once the
# frame is verified its pixels are exactly the machine's frame memory (a
# screenshot of the root window with xwd, decoded, the window found in it
# and compared pixel for pixel with the machine's own -o output).
# Fails, with a line saying why, when Xvfb or xwd is not installed (tools/deps.sh
# lists them among the test packages).
# Last line: "e2e_window: N passed, M failed"; exit status 1 on failure.
set -u
B=${1:-build}
EMU=$B/senko-emu
HOST=$B/senko-host
pass=0
fail=0
XPID=""
HPID=""
T=$(mktemp -d /tmp/e2e_window.XXXXXX)

export SENKO_LINK_TIMEOUT=30
cleanup() {
    [ -n "$HPID" ] && kill "$HPID" 2>/dev/null
    [ -n "$XPID" ] && kill "$XPID" 2>/dev/null
    rm -rf "$T"
}
trap cleanup EXIT INT TERM

ok() { pass=$((pass + 1)); echo "ok   $*"; }
ko() { fail=$((fail + 1)); echo "FAIL $*"; }
finish() {
    echo "e2e_window: $pass passed, $fail failed"
    [ "$fail" = 0 ]
    exit $?
}
show() { [ -f "$1" ] && tail -8 "$1" | sed 's/^/     | /'; }

for tool in Xvfb xwd python3; do
    if ! command -v "$tool" >/dev/null 2>&1; then
        ko "$tool is not installed (apt-get install xvfb x11-apps): the window test cannot run"
        finish
    fi
done
for p in "$EMU" "$HOST"; do
    [ -x "$p" ] || { ko "$p is not built"; finish; }
done

# ---- an X server of our own ----------------------------------------------------
Xvfb -displayfd 3 -screen 0 800x700x24 -nolisten tcp 3>"$T/display" >/dev/null 2>"$T/xvfb.err" &
XPID=$!
n=0
while [ ! -s "$T/display" ] && [ "$n" -lt 100 ]; do sleep 0.1; n=$((n + 1)); done
if [ ! -s "$T/display" ]; then
    ko "Xvfb did not start: $(tail -1 "$T/xvfb.err")"
    finish
fi
export DISPLAY=":$(cat "$T/display")"
ok "Xvfb on $DISPLAY"

# region SHOT.xwd REF.ppm MODE: find the 512x512 window in a root-window dump
# and compare it with the reference.  MODE final: must be identical.  MODE
# live: must be neither black nor yet the final picture, with some rows drawn.
region() {
    python3 - "$1" "$2" "$3" "$T/pos" <<'PY'
import os, struct, sys
shot, ref, mode, posf = sys.argv[1:5]
d = open(shot, "rb").read()
h = struct.unpack(">25I", d[:100])
hsize, W, H, order, bpp, bpl, ncol = h[0], h[4], h[5], h[7], h[11], h[12], h[19]
rm, gm, bm = h[14], h[15], h[16]
# TrueColor, 24 bits of colour in 3 or 4 bytes a pixel (bits_per_pixel 24 or
# 32), rows bytes_per_line apart (padded)
Bpp = bpp // 8
assert bpp in (24, 32) and h[13] in (4, 5), "expects a TrueColor visual"
px = d[hsize + 12 * ncol:]
def sh(m): return (m & -m).bit_length() - 1
rs, gs, bs = sh(rm), sh(gm), sh(bm)
rows = []
for y in range(H):
    line = px[y * bpl:y * bpl + Bpp * W]
    if Bpp == 4:
        v = struct.unpack(("<%dI" if order == 0 else ">%dI") % W, line)
    else:
        v = [int.from_bytes(line[3 * i:3 * i + 3], "little" if order == 0 else "big") for i in range(W)]
    rows.append(bytes(b for p in v for b in ((p & rm) >> rs, (p & gm) >> gs, (p & bm) >> bs)))
r = open(ref, "rb").read()[-512 * 512 * 3:]
R = [r[y * 1536:(y + 1) * 1536] for y in range(512)]
if mode == "final":
    # find row 256 of the picture in the screenshot, then check all 512 rows
    for y in range(H):
        x = rows[y].find(R[256])
        while x >= 0 and x % 3:
            x = rows[y].find(R[256], x + 1)
        if x < 0: continue
        oy, ox = y - 256, x // 3
        if oy < 0 or oy + 512 > H: continue
        if all(rows[oy + j][3 * ox:3 * ox + 1536] == R[j] for j in range(512)):
            open(posf, "w").write("%d %d" % (ox, oy))
            print("window at %d,%d: all 512x512 pixels identical" % (ox, oy)); sys.exit(0)
    print("the picture was not found in the screenshot"); sys.exit(1)
ox, oy = map(int, open(posf).read().split())
got = [rows[oy + j][3 * ox:3 * ox + 1536] for j in range(512)]
black = sum(1 for g in got if g.count(0) == 1536)
same = sum(1 for j in range(512) if got[j] == R[j])
print("mid-frame: %d rows still black, %d rows already final" % (black, same))
sys.exit(0 if black < 512 and same < 512 else 1)
PY
}

cat >"$T/small.scn" <<'EOF'
senko 1
camera eye 1.2 -2.6 1.7 look 0 0.4 0.3 fov 45
exposure 200
ambient 5
background 20 24 48
lamp tube from -0.3 0 1.6 to 0.5 0.4 1.6 intensity 250
box floor min -1.5 -1.5 -0.05 max 1.5 2 0 color 0.7 0.7 0.62
box crate min -0.6 0.2 0 max -0.1 0.7 0.5 color 0.85 0.45 0.3
box tower min 0.3 0.6 0 max 0.6 0.9 0.8 color 0.35 0.55 0.85
end
EOF
if ! timeout 60 "$EMU" "$T/small.scn" -o "$T/ref.ppm" 2>"$T/ref.err"; then
    ko "senko-emu renders the test scene"; show "$T/ref.err"; finish
fi

# ---- the finished frame in the window ----------------------------------------------
"$HOST" --window --hold 8 -o "$T/win.ppm" -- "$EMU" "$T/small.scn" --link stdio \
    >/dev/null 2>"$T/host.err" &
HPID=$!
n=0
while [ ! -s "$T/win.ppm" ] && kill -0 "$HPID" 2>/dev/null && [ "$n" -lt 300 ]; do
    sleep 0.1; n=$((n + 1))
done
if [ -s "$T/win.ppm" ]; then
    sleep 0.5
    timeout 10 xwd -root -silent >"$T/final.xwd" 2>"$T/xwd.err"
    if out=$(region "$T/final.xwd" "$T/ref.ppm" final 2>&1); then ok "window: $out"
    else ko "window: $out"; fi
else
    ko "window: the host wrote no verified frame"; show "$T/host.err"
fi
# it holds for --hold 8 s, then exits 0 by itself
n=0
while kill -0 "$HPID" 2>/dev/null && [ "$n" -lt 150 ]; do sleep 0.1; n=$((n + 1)); done
if kill -0 "$HPID" 2>/dev/null; then
    ko "window: still open 15 s after the frame (--hold 8)"; kill "$HPID"
else
    wait "$HPID"; rc=$?
    [ "$rc" = 0 ] && ok "window: closed after --hold, exit 0" || { ko "window: exit $rc"; show "$T/host.err"; }
fi
HPID=""

# ---- scan lines as they arrive: a screenshot mid-frame (slow line) ------------------------
if [ -s "$T/pos" ]; then
    rm -f "$T/slow.ppm"
    "$HOST" --window --hold 0 -o "$T/slow.ppm" -- "$EMU" "$T/small.scn" --link stdio \
        --baud 38400 >/dev/null 2>"$T/slow.err" &
    HPID=$!
    # wait until the window shows something, then take the shot
    shot=no
    n=0
    while kill -0 "$HPID" 2>/dev/null && [ ! -s "$T/slow.ppm" ] && [ "$n" -lt 100 ]; do
        sleep 0.2; n=$((n + 1))
        timeout 10 xwd -root -silent >"$T/mid.xwd" 2>/dev/null || continue
        [ -s "$T/slow.ppm" ] && break
        if out=$(region "$T/mid.xwd" "$T/ref.ppm" live 2>&1); then shot=yes; break; fi
    done
    if [ "$shot" = yes ]; then ok "window: lines drawn while they arrive ($out)"
    else ko "window: no partly drawn window seen mid-frame (${out:-no shot})"; fi
    n=0
    while kill -0 "$HPID" 2>/dev/null && [ "$n" -lt 600 ]; do sleep 0.1; n=$((n + 1)); done
    kill "$HPID" 2>/dev/null
    wait "$HPID"; rc=$?
    [ "$rc" = 0 ] && [ -s "$T/slow.ppm" ] && ok "window at 38400 baud: frame complete, exit 0" \
        || { ko "window at 38400 baud: exit $rc"; show "$T/slow.err"; }
    HPID=""
fi

# ---- no display: one clear line, exit 4 -------------------------------------------------
DISPLAY=:999 timeout 20 "$HOST" --window -o "$T/nod.png" -- "$EMU" "$T/small.scn" --link stdio \
    2>"$T/nodisp.err"
rc=$?
if [ "$rc" = 4 ] && grep -q "window" "$T/nodisp.err" && [ ! -e "$T/nod.png" ]; then
    ok "no display: exit 4: $(tail -1 "$T/nodisp.err")"
else
    ko "no display: exit $rc"; show "$T/nodisp.err"
fi

finish
