#!/bin/sh
# fuzz.sh BUILD [SECONDS] -- run the libFuzzer target for the host's link
# decoder ($(BUILD)/fuzz, from tests/fuzz_proto.c) for SECONDS (default 60),
# on a seed corpus it writes itself (valid packets of every type, a clean
# stream, pure garbage).  Crashes are written to BUILD/fuzz-crashes/.
# Prints "fuzz: N passed, M failed" last; exit status 1 on a finding.
set -u
B=${1:-build}
SECS=${2:-60}
F=$B/fuzz
if [ ! -x "$F" ]; then
    echo "fuzz: $F is not built (make BUILD=$B $F needs clang with libFuzzer)"
    echo "fuzz: 0 passed, 1 failed"
    exit 1
fi
C=$B/fuzz-corpus
X=$B/fuzz-crashes
mkdir -p "$C" "$X"
python3 - "$C" <<'PY'
import os, struct, sys
d = sys.argv[1]
def w(name, b): open(os.path.join(d, name), "wb").write(b)
def pkts(mode, ps): return bytes([mode]) + b"".join(bytes([len(p)]) + p for p in ps)
seq = lambda t, s, body: bytes([t]) + struct.pack("<H", s) + body
line_raw = seq(0x83, 1, struct.pack("<HHHB", 10, 0, 4, 0) + bytes(range(12)))
line_dlt = seq(0x83, 2, struct.pack("<HHHB", 11, 5, 70, 1) + bytes([0xFE, 9, 9, 9, 0x45, 0x80 | 33, 0x88, 0x3F, 0x03]))
begin = seq(0x82, 3, struct.pack("<I", 1))
end = seq(0x84, 4, struct.pack("<II", 1, 0x12345678))
halt = seq(0x85, 5, b"\0")
w("rx-packets", pkts(64, [begin, line_raw, line_dlt, end, halt]))
w("rx-reordered", pkts(64, [line_dlt, begin, line_raw, halt, end]))
w("rx-garbage", bytes([0]) + os.urandom(600))
w("rx-syncs", bytes([0]) + b"\x1a\xcf\x1a\xcf\x00\x1a\xcf\xff\x1a" * 20)
w("line", bytes([128, 40]) + bytes([0xFE, 1, 2, 3, 0x55, 0x20, 0x99, 0x87]))
hello = bytes([0x40]) + b"SNK" + bytes([2, 1, 32]) + struct.pack("<I", 7)
ack = bytes([0x41]) + struct.pack("<HI", 1, 5)
nak = bytes([0x42]) + struct.pack("<H", 0)
w("tx-packets", pkts(192, [hello, ack, nak, bytes([0x43, 0, 0, 0, 0]), bytes([0x45]), bytes([0x44, 0])]))
PY
"$F" -max_total_time="$SECS" -max_len=4096 -timeout=10 -artifact_prefix="$X/" \
    -print_final_stats=1 "$C" >"$B/fuzz.log" 2>&1
rc=$?
tail -5 "$B/fuzz.log"
if [ "$rc" = 0 ]; then
    echo "fuzz: 1 passed, 0 failed"
else
    grep -E "ERROR|SUMMARY|artifact" "$B/fuzz.log" | head -5
    echo "fuzz: 0 passed, 1 failed"
    exit 1
fi
