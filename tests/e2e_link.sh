#!/bin/sh
# e2e_link.sh BUILD -- the link end to end: machine (senko-emu) -> link ->
# display simulator (senko-host), over stdio, pty, TCP (127.0.0.1 only) and
# unix sockets, clean and with line noise (several seeds), and the faults:
# garbage on the line, a silent machine, a failing machine, the host killed
# mid-frame and another attaching, a host attaching after the frame.
#
# Every received picture is compared pixel for pixel with the machine's own
# -o output of the same scene (PPM: the pixel bytes; PNG: decoded).  Every
# command runs under timeout(1); the whole script takes well under 2 min.
# Last line: "e2e_link: N passed, M failed"; exit status 1 on any failure.
set -u
B=${1:-build}
EMU=$B/senko-emu
HOST=$B/senko-host
T=$(mktemp -d /tmp/e2e_link.XXXXXX)
pass=0
fail=0
PIDS=""

cleanup() {
    for p in $PIDS; do kill -9 "$p" 2>/dev/null; done
    rm -rf "$T"
}
# A machine left without a host gives up by itself after this many seconds
# (dev_serial.c), so nothing outlives the script for long even if it is killed.
export SENKO_LINK_TIMEOUT=30
trap cleanup EXIT INT TERM

ok() { pass=$((pass + 1)); echo "ok   $*"; }
ko() { fail=$((fail + 1)); echo "FAIL $*"; }
finish() {
    echo "e2e_link: $pass passed, $fail failed"
    [ "$fail" = 0 ]
    exit $?
}
show() { # the last lines of a log, indented, for a failure
    [ -f "$1" ] && sed -n '1,200p' "$1" | tail -8 | sed 's/^/     | /'
}

for p in "$EMU" "$HOST"; do
    if [ ! -x "$p" ]; then
        ko "$p is not built"
        finish
    fi
done

# pxsum FILE: a checksum of the decoded pixels (PPM P6 or 8-bit RGB PNG).
pxsum() {
    python3 - "$1" <<'PY'
import hashlib, struct, sys, zlib
d = open(sys.argv[1], "rb").read()
if d[:2] == b"P6":
    f, i = [], 2
    while len(f) < 3:
        while d[i:i+1].isspace(): i += 1
        if d[i:i+1] == b"#":
            while d[i:i+1] != b"\n": i += 1
            continue
        j = i
        while not d[j:j+1].isspace(): j += 1
        f.append(int(d[i:j])); i = j
    w, h, px = f[0], f[1], d[i+1:i+1+f[0]*f[1]*3]
elif d[:8] == b"\x89PNG\r\n\x1a\n":
    i, idat = 8, b""
    while i < len(d):
        n, t = struct.unpack(">I4s", d[i:i+8])
        c = d[i+8:i+8+n]
        if t == b"IHDR":
            w, h, bd, ct, _, _, il = struct.unpack(">IIBBBBB", c)
            assert bd == 8 and ct == 2 and il == 0, "not 8-bit RGB"
        elif t == b"IDAT":
            idat += c
        i += 12 + n
    raw, s, out, prev = zlib.decompress(idat), w * 3, bytearray(), bytearray(w * 3)
    for y in range(h):
        ft, r = raw[y*(s+1)], bytearray(raw[y*(s+1)+1:(y+1)*(s+1)])
        if ft == 1:
            for x in range(3, s): r[x] = (r[x] + r[x-3]) & 255
        elif ft == 2:
            for x in range(s): r[x] = (r[x] + prev[x]) & 255
        elif ft == 3:
            for x in range(s): r[x] = (r[x] + ((r[x-3] if x >= 3 else 0) + prev[x]) // 2) & 255
        elif ft == 4:
            for x in range(s):
                a = r[x-3] if x >= 3 else 0; b = prev[x]; c = prev[x-3] if x >= 3 else 0
                p = a + b - c; pa, pb, pc = abs(p-a), abs(p-b), abs(p-c)
                r[x] = (r[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        out += r; prev = r
    px = bytes(out)
else:
    sys.exit("pxsum: %s: not a PPM or PNG" % sys.argv[1])
print("%dx%d:%s" % (w, h, hashlib.sha256(px).hexdigest()))
PY
}

# same NAME GOT: GOT exists and has the reference's pixels.
same() {
    if [ ! -s "$2" ]; then
        ko "$1: no picture written"
        return 1
    fi
    g=$(pxsum "$2" 2>&1)
    if [ "$g" = "$REFSUM" ]; then
        ok "$1: pixels identical to the machine's own -o"
    else
        ko "$1: pixels differ ($g vs $REFSUM)"
        return 1
    fi
}

# waitfile FILE PATTERN SECONDS: until FILE has a line matching PATTERN.
waitfile() {
    n=0
    while [ "$n" -lt $(($3 * 10)) ]; do
        grep -Eq "$2" "$1" 2>/dev/null && return 0
        sleep 0.1
        n=$((n + 1))
    done
    return 1
}

# waitpid PID SECONDS: until PID exits; then its status is in $st (124 if
# it did not exit in time: it is killed).
waitpid() {
    n=0
    while kill -0 "$1" 2>/dev/null && [ "$n" -lt $(($2 * 10)) ]; do
        sleep 0.1
        n=$((n + 1))
    done
    if kill -0 "$1" 2>/dev/null; then
        kill -9 "$1" 2>/dev/null
        wait "$1" 2>/dev/null
        st=124
    else
        wait "$1"
        st=$?
    fi
}

freeport() {
    python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

# A small, quick scene: a floor, a box and a pyramid under one tube.
cat >"$T/small.scn" <<'EOF'
senko 1
camera eye 1.2 -2.6 1.7 look 0 0.4 0.3 fov 45
exposure 200
ambient 5
background 20 24 48
lamp tube from -0.3 0 1.6 to 0.5 0.4 1.6 intensity 250
box floor min -1.5 -1.5 -0.05 max 1.5 2 0 color 0.7 0.7 0.62
box crate min -0.6 0.2 0 max -0.1 0.7 0.5 color 0.85 0.45 0.3
polyhedron pyramid color 0.9 0.8 0.35
  v 0.2 -0.2 0
  v 0.7 -0.2 0
  v 0.7 0.3 0
  v 0.2 0.3 0
  v 0.45 0.05 0.45
  f 1 2 3 4
  f 5 2 1
  f 5 3 2
  f 5 4 3
  f 5 1 4
end
EOF
S=$T/small.scn

# ---- the reference: the machine's own picture -----------------------------
if ! timeout 60 "$EMU" "$S" -o "$T/ref.ppm" 2>"$T/ref.err"; then
    ko "senko-emu renders the test scene"
    show "$T/ref.err"
    finish
fi
REFSUM=$(pxsum "$T/ref.ppm")
ok "senko-emu renders the test scene ($REFSUM)"

# ---- stdio: the host starts the machine -------------------------------------
timeout 60 "$HOST" -o "$T/stdio.ppm" -- "$EMU" "$S" --link stdio 2>"$T/stdio.err"
rc=$?
if [ "$rc" = 0 ]; then ok "stdio: exit 0"; else ko "stdio: exit $rc"; show "$T/stdio.err"; fi
same "stdio" "$T/stdio.ppm"
timeout 60 "$HOST" -o "$T/stdio.png" -- "$EMU" "$S" --link stdio 2>"$T/stdio-png.err"
rc=$?
if [ "$rc" = 0 ]; then same "stdio, PNG decoded" "$T/stdio.png"
else ko "stdio PNG: exit $rc"; show "$T/stdio-png.err"; fi
timeout 60 "$HOST" --frames 1 -o "$T/f%03d.ppm" -- "$EMU" "$S" --link stdio 2>"$T/frames.err"
rc=$?
if [ "$rc" = 0 ] && [ -s "$T/f001.ppm" ]; then same "--frames 1 with %03d" "$T/f001.ppm"
else ko "--frames 1 -o f%03d.ppm: exit $rc, $(ls "$T" | grep '^f0' | tr '\n' ' ')"; show "$T/frames.err"; fi
grep -q "exited with a non-zero status" "$T/stdio.err" \
    && ko "stdio: the machine exited non-zero after the host left" \
    || ok "stdio: the machine exited cleanly when the host left"

# ---- noise on the line: every frame still bit-identical ----------------------
for seed in 1 2 3; do
    timeout 30 "$HOST" --timeout 10 -o "$T/noise$seed.ppm" -- "$EMU" "$S" --link stdio \
        --line-noise "ber=1e-3,drop=1e-3,seed=$seed" 2>"$T/noise$seed.err"
    rc=$?
    if [ "$rc" = 0 ]; then same "stdio, BER 1e-3 + drops, seed $seed" "$T/noise$seed.ppm"
    else ko "stdio, BER 1e-3 + drops, seed $seed: exit $rc"; show "$T/noise$seed.err"; fi
done

# ---- served links: pty, tcp, unix -------------------------------------------
# serve NAME SPEC [emu options]: start the machine serving SPEC in the background.
serve() {
    name=$1
    spec=$2
    shift 2
    "$EMU" "$S" --link "$spec" "$@" >/dev/null 2>"$T/$name.emu.err" &
    epid=$!
    PIDS="$PIDS $epid"
}

# attach NAME SPEC: attach a host, compare, and check the machine then exits 0
# (a failure shows the machine's log: serve's $name, which NAME need not be).
attach() {
    timeout 30 "$HOST" --timeout 10 --link "$2" -o "$T/$1.ppm" 2>"$T/$1.host.err"
    rc=$?
    if [ "$rc" = 0 ]; then ok "$1: host exit 0"; else ko "$1: host exit $rc"; show "$T/$1.host.err"; fi
    same "$1" "$T/$1.ppm"
    waitpid "$epid" 10
    if [ "$st" = 0 ]; then ok "$1: the machine exited 0 after the host left"
    else ko "$1: the machine's exit status $st"; show "$T/$name.emu.err"; show "$T/$1.host.err"; fi
}

serve pty pty
if waitfile "$T/pty.emu.err" '/dev/pts/[0-9]+' 15; then
    ptspath=$(grep -Eo '/dev/pts/[0-9]+' "$T/pty.emu.err" | head -1)
    attach pty "pty:$ptspath"
else
    ko "pty: the machine printed no /dev/pts path"
    show "$T/pty.emu.err"
    kill -9 "$epid" 2>/dev/null
fi

# tty:PATH@BAUD is for real serial ports; a pty slave is a tty too (termios raw 8N1)
serve ttyv pty
if waitfile "$T/ttyv.emu.err" '/dev/pts/[0-9]+' 15; then
    ptspath=$(grep -Eo '/dev/pts/[0-9]+' "$T/ttyv.emu.err" | head -1)
    attach "tty:PATH@BAUD (a pty's slave)" "tty:$ptspath@115200"
else
    ko "tty: the machine printed no /dev/pts path"
    kill -9 "$epid" 2>/dev/null
fi

port=$(freeport)
serve tcp "tcp:127.0.0.1:$port"
attach tcp "tcp:127.0.0.1:$port"

serve unix "unix:$T/link.sock"
attach unix "unix:$T/link.sock"

port=$(freeport)
serve tcpnoise "tcp:127.0.0.1:$port" --line-noise ber=1e-3,drop=1e-3,seed=7
attach "tcp, BER 1e-3 + drops, seed 7" "tcp:127.0.0.1:$port"

# ---- the noise targets, short (make bench measures them in full) ------------------
# late attach over TCP: clean, then BER 3e-3 + drops 1e-3 (seed 3 took 79 s and 10x the bytes
# with version 1) and BER 1e-2 + drops 1e-3 (version 1 called such a machine garbage): the frame
# bit-identical, within 5x the clean run's bytes; never "garbage"
late_bytes() { # late_bytes NAME [emu options]: attach after the frame; bytes in, or empty
    name=$1; shift
    port=$(freeport)
    serve "$name" "tcp:127.0.0.1:$port" "$@"
    sleep 1.5
    timeout 60 "$HOST" -q --timeout 20 --stats "$T/$name.json" --link "tcp:127.0.0.1:$port" \
        -o "$T/$name.ppm" 2>"$T/$name.host.err"
    rc=$?
    waitpid "$epid" 10
    [ "$rc" = 0 ] && python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["first_frame_bytes_in"])' \
        "$T/$name.json" 2>/dev/null
}
clean=$(late_bytes lateclean)
for n in "3e-3 1e-3 3" "1e-2 1e-3 1"; do
    set -- $n
    b=$(late_bytes "late$1" --line-noise "ber=$1,drop=$2,seed=$3")
    if [ -n "$b" ] && [ -n "$clean" ]; then
        same "BER $1 + drops $2, seed $3, late attach" "$T/late$1.ppm"
        if [ "$b" -le $((5 * clean)) ]; then ok "BER $1 + drops $2, seed $3: $b bytes, $(python3 -c "print('%.2f' % ($b / $clean))")x the clean $clean"
        else ko "BER $1 + drops $2, seed $3: $b bytes, over 5x the clean $clean"; fi
    else
        ko "BER $1 + drops $2, seed $3: no frame (clean: ${clean:-none})"
        show "$T/late$1.host.err"
    fi
    grep -q garbage "$T/late$1.host.err" "$T/late$1.emu.err" && ko "BER $1: a genuine machine was called garbage" \
        || ok "BER $1: nobody said garbage"
done

# ---- a host attaching after the frame is finished gets the whole frame --------
port=$(freeport)
serve late "tcp:127.0.0.1:$port"
sleep 2
attach "tcp, attached after the frame" "tcp:127.0.0.1:$port"

# ---- the host killed mid-frame; another attaches and gets the full frame ---------
# 230400 baud: the frame takes ~3 s on the wire, so the kill at 1 s lands mid-frame.
for kind in tcp unix; do
    if [ "$kind" = tcp ]; then spec="tcp:127.0.0.1:$(freeport)"; else spec="unix:$T/re.sock"; fi
    serve "re$kind" "$spec" --baud 230400
    "$HOST" --link "$spec" -o "$T/re$kind-first.ppm" >/dev/null 2>"$T/re$kind-first.err" &
    hpid=$!
    PIDS="$PIDS $hpid"
    sleep 1
    if kill -0 "$hpid" 2>/dev/null; then
        kill -9 "$hpid"
        wait "$hpid" 2>/dev/null
        [ -e "$T/re$kind-first.ppm" ] && ko "$kind reattach: the killed host left a picture" \
            || ok "$kind reattach: the host killed mid-frame left no picture"
        attach "$kind reattach: a second host" "$spec"
    else
        ko "$kind reattach: the first host finished within 1 s (frame too fast to test)"
        kill -9 "$epid" 2>/dev/null
    fi
done

# ---- the host (stdio) killed mid-frame: the machine it started exits by itself ---------
if command -v pgrep >/dev/null 2>&1; then
    "$HOST" -o "$T/orphan.ppm" -- "$EMU" "$S" --link stdio --baud 230400 >/dev/null 2>"$T/orphan.err" &
    hpid=$!
    PIDS="$PIDS $hpid"
    sleep 1
    mpid=$(pgrep -P "$hpid" | head -1)
    kill -9 "$hpid" 2>/dev/null
    wait "$hpid" 2>/dev/null
    if [ -z "$mpid" ]; then
        ko "stdio host killed: no machine child found"
    else
        PIDS="$PIDS $mpid"
        n=0
        while kill -0 "$mpid" 2>/dev/null && [ "$n" -lt 100 ]; do sleep 0.1; n=$((n + 1)); done
        if kill -0 "$mpid" 2>/dev/null; then ko "stdio host killed mid-frame: the machine still runs after 10 s"
        else ok "stdio host killed mid-frame: the machine exited by itself in $((n / 10)).$((n % 10)) s"; fi
    fi
else
    ko "pgrep is not installed (procps): the orphaned-machine case cannot run"
fi

# ---- faults -------------------------------------------------------------------------
# fault NAME LIMIT_S HOST-ARGS...: exit 4 within LIMIT_S, no picture, one clear line.
fault() {
    name=$1
    limit=$2
    shift 2
    rm -f "$T/fault.png"
    t0=$(date +%s)
    timeout $((limit + 10)) "$HOST" -o "$T/fault.png" "$@" 2>"$T/fault.err"
    rc=$?
    dt=$(($(date +%s) - t0))
    if [ "$rc" = 4 ] && [ "$dt" -le "$limit" ] && [ ! -e "$T/fault.png" ]; then
        ok "$name: exit 4 in ${dt} s, no picture: $(tail -1 "$T/fault.err")"
    else
        ko "$name: exit $rc after ${dt} s (want 4 within $limit s), picture: $([ -e "$T/fault.png" ] && echo yes || echo no)"
        show "$T/fault.err"
    fi
}
fault "garbage (urandom) on the line" 12 -- sh -c 'exec cat /dev/urandom'
fault "slow garbage on the line" 15 -- sh -c 'while :; do head -c 64 /dev/urandom; sleep 0.1; done'
fault "silent machine" 10 --timeout 3 -- sleep 30
fault "machine exits at once" 10 -- sh -c 'exit 2'
fault "nothing serving on the tcp port" 10 --timeout 2 --link "tcp:127.0.0.1:$(freeport)"
fault "usb without a device" 10 --timeout 2 --link usb:1209:0001
grep -q "no USB transport" "$T/fault.err" && ko "usb: senko-host was built without its USB transport" \
    || ok "usb: the USB transport is linked in ($(tail -1 "$T/fault.err" | cut -c1-60)...)"
# ---- peers that are not machines: tiny TCP servers ----------------------------------
# peer KIND: start a TCP server on a free port (echo: sends back every byte it
# receives; close: accepts and closes at once); its port in $pport, its count of
# accepted connections in $T/peer.count.
peer() {
    rm -f "$T/peer.port" "$T/peer.count"
    python3 - "$1" "$T/peer.port" "$T/peer.count" <<'PY' &
import socket, sys, threading
kind, portf, countf = sys.argv[1:4]
srv = socket.socket(); srv.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
srv.bind(("127.0.0.1", 0)); srv.listen(64); srv.settimeout(60)
open(portf + ".tmp", "w").write(str(srv.getsockname()[1]))
import os; os.rename(portf + ".tmp", portf)
n = 0
def echo(c):
    try:
        while True:
            b = c.recv(65536)
            if not b:
                break
            c.sendall(b)
    except OSError:
        pass
    c.close()
try:
    while True:
        c, _ = srv.accept()
        n += 1
        open(countf, "w").write(str(n))
        if kind == "echo":
            threading.Thread(target=echo, args=(c,), daemon=True).start()
        else:
            c.close()
except OSError:
    pass
PY
    ppid=$!
    PIDS="$PIDS $ppid"
    n=0
    while [ ! -s "$T/peer.port" ] && [ "$n" -lt 100 ]; do sleep 0.1; n=$((n + 1)); done
    pport=$(cat "$T/peer.port" 2>/dev/null)
}
# an echo peer: the host's own HELLOs come back with a good FCS; before, they kept the link
# "alive" for ever (no exit after 120 s); now they are no sign of life
peer echo
fault "an echo peer" 15 --link "tcp:127.0.0.1:$pport"
grep -q "own packets back" "$T/fault.err" && ok "echo peer: the host says it echoes our packets" \
    || ko "echo peer: the message does not say so: $(tail -1 "$T/fault.err")"
kill "$ppid" 2>/dev/null; wait "$ppid" 2>/dev/null
# a peer that accepts and closes at once: before, 107,389 re-attaches in 30 s without end; now
# the deadline runs from the last valid machine packet, attempts back off, exit 4
peer close
fault "a peer that closes every connection" 20 --stats "$T/close.json" --link "tcp:127.0.0.1:$pport"
grep -q "closes every connection and may not be a senko machine" "$T/fault.err" \
    && ok "close peer: the host says the peer closes every connection" \
    || ko "close peer: the message does not say so: $(tail -1 "$T/fault.err")"
count=$(cat "$T/peer.count" 2>/dev/null || echo 0)
if [ "$count" -ge 2 ] && [ "$count" -le 40 ]; then ok "close peer: $count connections in all (backing off)"
else ko "close peer: $count connections (want 2..40)"; fi
connects=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["connects"])' "$T/close.json" 2>/dev/null)
[ "$connects" = "$count" ] && ok "close peer: --stats counts the $connects connections" \
    || ko "close peer: --stats connects $connects, the peer saw $count"
kill "$ppid" 2>/dev/null; wait "$ppid" 2>/dev/null

printf 'senko 1\nbox oops\n' >"$T/bad.scn"
fault "machine rejects its scene" 20 -- "$EMU" "$T/bad.scn" --link stdio
grep -Eq "(status|code) 2" "$T/fault.err" && ok "bad scene: the host names the machine's code 2" \
    || ko "bad scene: the message does not name the machine's code 2"

# ---- usage ------------------------------------------------------------------------
for args in "" "--link stdio -o x.png" "--link usb:zz -o x.png" "--frames 0 --link pty:/x" \
            "-o x.jpg --link tcp:127.0.0.1:1" "--bogus"; do
    # shellcheck disable=SC2086
    timeout 10 "$HOST" $args >/dev/null 2>"$T/usage.err"
    rc=$?
    if [ "$rc" = 1 ]; then ok "usage '$args': exit 1"; else ko "usage '$args': exit $rc"; show "$T/usage.err"; fi
done
timeout 10 "$HOST" --help | grep -q -- "--frames" && ok "--help documents --frames" || ko "--help"

finish
