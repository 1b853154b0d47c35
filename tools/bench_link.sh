#!/bin/sh
# bench_link.sh BUILD [OUT.json] -- the link's figures for `make bench`
# (tools/bench.py calls it and merges OUT.json into build/bench.json).
#
# Per shipped scene, over real links on this machine (127.0.0.1 only):
#   live   the host starts the machine on its stdio and receives the frame
#          while it is drawn (both passes of the two-pass flow go over the
#          line): wire bytes in, the pixel bytes those LINEs carried raw
#          (3 per pixel) against their compressed size;
#   late   the machine serves TCP, renders, and a host attaches after the
#          frame is done and receives the whole frame memory once: the bytes
#          one frame needs on the wire (raw = 786,432 pixel bytes + framing),
#          and the unthrottled throughput (time from attach to verified).
# Time per frame at emulated 9600 and 115,200 baud is *computed* from the
# late wire bytes (10 bit times a byte, 8N1); one scene is also measured at
# 115,200 baud to check the computation.  Line noise (fig7a, late attach,
# unthrottled): BER 1e-4 to 1e-2 with byte drops, seeds 1-10 at the issue's
# target BER 3e-3 + drops 1e-3 (BENCH_NOISE_SEEDS), and the same lines with the
# FEC off (SENKO_LINK_FEC=off); each frame compared with the machine's own.
# Prints a table; writes the JSON object to OUT.json (default BUILD/bench_link.json).
set -u
B=${1:-build}
OUT=${2:-$B/bench_link.json}
exec python3 - "$B" "$OUT" <<'PY'
import glob, json, os, socket, subprocess, sys, tempfile, time

B, OUT = sys.argv[1], sys.argv[2]
EMU, HOST = os.path.join(B, "senko-emu"), os.path.join(B, "senko-host")
TMP = tempfile.mkdtemp(prefix="bench-link-")
FRAME = 512 * 512 * 3
for p in (EMU, HOST):
    if not os.access(p, os.X_OK):
        sys.exit("bench_link: %s is not built" % p)

def log(*a):
    print(*a, flush=True)

def freeport():
    s = socket.socket(); s.bind(("127.0.0.1", 0)); p = s.getsockname()[1]; s.close(); return p

def host(args, timeout, env=None):
    st = os.path.join(TMP, "stats.json")
    if os.path.exists(st): os.remove(st)
    t0 = time.time()
    p = subprocess.run([HOST, "-q", "--stats", st] + args, stderr=subprocess.PIPE,
                       text=True, timeout=timeout, env=env)
    dt = time.time() - t0
    if p.returncode != 0 or not os.path.exists(st):
        raise RuntimeError("senko-host exit %d: %s" % (p.returncode, p.stderr.strip()[-300:]))
    with open(st) as f:
        s = json.load(f)
    s["wall_s"] = dt
    s["stderr"] = p.stderr
    return s

def pixels(path):
    """The pixel bytes of a binary PPM (P6)."""
    d = open(path, "rb").read()
    f, i = [], 2
    while len(f) < 3:
        while d[i:i+1].isspace(): i += 1
        j = i
        while not d[j:j+1].isspace(): j += 1
        f.append(int(d[i:j])); i = j
    return d[i+1:]

def render_time(scene):
    t0 = time.time()
    p = subprocess.run([EMU, scene, "-o", os.path.join(TMP, "ref.ppm")], stderr=subprocess.PIPE,
                       text=True, timeout=600)
    if p.returncode != 0:
        raise RuntimeError("senko-emu exit %d: %s" % (p.returncode, p.stderr.strip()[-200:]))
    return time.time() - t0

def late(scene, render_s, emu_extra=(), timeout=600, env=None, out=None):
    """Serve TCP, wait for the render, attach: the whole frame memory once."""
    port = freeport()
    spec = "tcp:127.0.0.1:%d" % port
    e = subprocess.Popen([EMU, scene, "--link", spec] + list(emu_extra),
                         stderr=subprocess.PIPE, text=True, env=env)
    try:
        time.sleep(render_s * 1.3 + 0.5)
        s = host(["--link", spec, "--timeout", "60"] + (["-o", out] if out else []), timeout, env)
    finally:
        try:
            e.wait(timeout=20)
        except subprocess.TimeoutExpired:
            e.kill(); e.wait()
    s["emu_stderr"] = e.stderr.read() if e.stderr else ""
    return s

scenes = sorted(glob.glob("scenes/*.scn"))
rows, res = [], {"scenes": {}, "notes": []}
log("link: bytes on the wire per frame, throughput (127.0.0.1, this machine)")
for sc in scenes:
    name = os.path.splitext(os.path.basename(sc))[0]
    try:
        rt = render_time(sc)
        lv = host(["--", EMU, sc, "--link", "stdio"], 600)
        lt = late(sc, rt)
    except (RuntimeError, subprocess.TimeoutExpired) as ex:
        log("  %-10s failed: %s" % (name, ex)); res["scenes"][name] = {"error": str(ex)}; continue
    xfer_s = max(lt["first_frame_ms"], 1) / 1000.0
    wire = lt["first_frame_bytes_in"]
    r = {
        "render_s": round(rt, 3),
        "live_wire_bytes": lv["first_frame_bytes_in"],
        "live_pixel_bytes_raw": lv["line_raw"], "live_pixel_bytes_coded": lv["line_code"],
        "live_frame_s": round(lv["first_frame_ms"] / 1000.0, 3),
        "frame_wire_bytes": wire, "frame_raw_bytes": FRAME,
        "frame_pixel_bytes_coded": lt["line_code"],
        "compression": round(FRAME / max(wire, 1), 2),
        "unthrottled_s": round(xfer_s, 3),
        "unthrottled_wire_Bps": round(wire / xfer_s),
        "unthrottled_pixel_Bps": round(FRAME / xfer_s),
        "s_at_9600_computed": round(wire / 960.0, 1),
        "s_at_115200_computed": round(wire / 11520.0, 2),
        "raw_s_at_9600_computed": round(FRAME / 960.0, 1),
    }
    res["scenes"][name] = r
    rows.append((name, r))

log("")
log("| scene | frame on the wire (late attach) | raw pixels | ratio | live run, both passes | unthrottled | at 115200 (computed) | at 9600 (computed) |")
log("|---|---:|---:|---:|---:|---:|---:|---:|")
for name, r in rows:
    log("| %s | %d B | %d B | %.1fx | %d B | %.2f MB/s wire, %.1f ms | %.1f s | %.0f s (raw: %.0f s) |" % (
        name, r["frame_wire_bytes"], FRAME, r["compression"], r["live_wire_bytes"],
        r["unthrottled_wire_Bps"] / 1e6, r["unthrottled_s"] * 1000,
        r["s_at_115200_computed"], r["s_at_9600_computed"], r["raw_s_at_9600_computed"]))
res["notes"].append("9600 and 115200 baud times are computed: late-attach wire bytes / (baud / 10), 8N1.")

# one real measurement at 115200 baud, to check the computation
if rows:
    name, r = min(rows, key=lambda t: t[1]["frame_wire_bytes"])
    sc = "scenes/%s.scn" % name
    try:
        m = late(sc, r["render_s"], ["--baud", "115200"], timeout=300)
        meas = m["first_frame_ms"] / 1000.0
        res["measured_115200"] = {"scene": name, "s": round(meas, 2),
                                  "computed_s": r["s_at_115200_computed"]}
        log("\nmeasured at --baud 115200, %s: %.2f s for the frame (computed %.2f s)" % (
            name, meas, r["s_at_115200_computed"]))
    except (RuntimeError, subprocess.TimeoutExpired) as ex:
        log("\nmeasured at 115200: failed: %s" % ex)

# ---- line noise: the targets of issue 13 (docs/protocol.md section 4) --------
# fig7a (the issue's scene), late attach over TCP, unthrottled.  Targets: at
# BER 3e-3 with drops 1e-3 every seed 1-10 delivers a bit-identical frame
# within 5x the clean run's wire bytes and in under 10 s; at BER 1e-2 (with
# drops 1e-3) the machine is never called garbage and the frame arrives.
# Also the same lines with the FEC off (SENKO_LINK_FEC=off: the ARQ and the
# adaptive packet size alone), to show what the FEC is for.
NOISE_SEEDS = int(os.environ.get("BENCH_NOISE_SEEDS", "10"))
nr = dict(rows)
nsc = "fig7a" if "fig7a" in nr else (min(rows, key=lambda t: t[1]["frame_wire_bytes"])[0] if rows else None)
if nsc:
    sc = "scenes/%s.scn" % nsc
    ref = pixels(os.path.join(TMP, "ref.ppm")) if render_time(sc) >= 0 else b""
    log("\n| line noise (%s, late attach over TCP, unthrottled) | FEC | seeds | frames bit-identical | wire bytes (worst) | x clean | time (worst) | bad blocks | NAKs |" % nsc)
    log("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    res["noise"] = []
    clean_bytes = None
    cases = [("0", "0", (1,), None, 60), ("1e-4", "1e-4", (1, 2), None, 60),
             ("1e-3", "1e-3", (1, 2), None, 60),
             ("3e-3", "1e-3", tuple(range(1, NOISE_SEEDS + 1)), None, 60),
             ("1e-2", "1e-3", tuple(range(1, min(NOISE_SEEDS, 5) + 1)), None, 120),
             ("1e-2", "0", (1,), None, 120),
             ("0", "0", (1,), "off", 60), ("1e-3", "1e-3", (1,), "off", 150),
             ("3e-3", "1e-3", (1,), "off", 150)]
    targets = {}
    for ber, drop, seeds, fec, tmo in cases:
        env = dict(os.environ)
        env.pop("SENKO_LINK_FEC", None)
        if fec:
            env["SENKO_LINK_FEC"] = fec
        got = []
        for seed in seeds:
            extra = [] if ber == "0" else ["--line-noise", "ber=%s,drop=%s,seed=%d" % (ber, drop, seed)]
            outp = os.path.join(TMP, "noise.ppm")
            if os.path.exists(outp): os.remove(outp)
            g = {"ber": float(ber), "drop": float(drop), "seed": seed, "fec": fec or "auto"}
            try:
                m = late(sc, max(r["render_s"] for n, r in rows if n == nsc), extra, timeout=tmo,
                         env=env, out=outp)
                t = max(m["first_frame_ms"], 1) / 1000.0
                g.update({"ok": True, "wire_bytes": m["first_frame_bytes_in"], "naks": m["naks"],
                          "bad_packets": m["pkts_bad"], "s": round(t, 3), "wall_s": round(m["wall_s"], 2),
                          "identical": os.path.exists(outp) and pixels(outp) == ref,
                          "garbage": "garbage" in m["stderr"] + m["emu_stderr"]})
            except (RuntimeError, subprocess.TimeoutExpired) as ex:
                g.update({"ok": False, "error": str(ex)[-200:], "identical": False,
                          "garbage": "garbage" in str(ex)})
            got.append(g)
            res["noise"].append(g)
        ok = [g for g in got if g["ok"]]
        if ber == "0" and not fec and ok:
            clean_bytes = ok[0]["wire_bytes"]
        wb = max((g["wire_bytes"] for g in ok), default=0)
        ws = max((g["s"] for g in ok), default=0)
        ident = sum(1 for g in got if g["identical"])
        xc = (wb / clean_bytes) if clean_bytes and wb else 0
        fail = [g for g in got if not g["ok"]]
        log("| ber=%s drop=%s | %s | %d | %d of %d | %d | %.2fx | %s | %d | %d |" % (
            ber, drop, fec or "auto", len(seeds), ident, len(seeds), wb, xc,
            ("%.2f s" % ws) + (" (%d not within %d s)" % (len(fail), tmo) if fail else ""),
            max((g["bad_packets"] for g in ok), default=0), max((g["naks"] for g in ok), default=0)))
        if not fec and ber == "3e-3":
            targets["ber3e-3_drop1e-3_all_seeds_identical"] = ident == len(seeds)
            targets["ber3e-3_drop1e-3_worst_x_clean_bytes"] = round(xc, 2)
            targets["ber3e-3_drop1e-3_worst_s"] = ws
            targets["ber3e-3_drop1e-3_met"] = ident == len(seeds) and 0 < xc <= 5 and ws < 10
        if not fec and ber == "1e-2" and drop != "0":
            targets["ber1e-2_frames_arrive"] = ident == len(seeds)
            targets["ber1e-2_never_garbage"] = not any(g["garbage"] for g in got)
    res["noise_targets"] = targets
    log("\n| noise target | measured |")
    log("|---|---|")
    for k, v in targets.items():
        log("| %s | %s |" % (k, v))

os.makedirs(os.path.dirname(os.path.abspath(OUT)), exist_ok=True)
with open(OUT, "w") as f:
    json.dump(res, f, indent=1)
log("\nwrote %s" % OUT)
PY
