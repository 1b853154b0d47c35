#!/usr/bin/env python3
"""bench.py BUILD -- senko's benchmark report (`make bench`).

Measures, on this machine, in one run (so figures compare as ratios):
  memory   per shipped scene: core peak at 48 kW (stack included), the
           per-phase breakdown, and the smallest --core-words it still
           renders in (binary search; the picture there must be identical
           to the one at 48 kW), with the allocation that decides it;
  scaling  a grid of N boxes under two lamps, N = 1, 4, 16, 64, 256 and
           beyond: peak words and frame time against N, and the largest N
           that fits in 48 kW;
  speed    frame time per scene (median of several runs, pass 1 and pass 2
           apart) beside build/senko-ref on the same scene, as a ratio;
  whole    the command as a user runs it (senko-emu SCENE -o x.png: start-up,
           reading, both passes, the PNG, exit; tools/bench_proc.py), CPU time
           median, beside senko-ref's whole run in the same run: fig7d and the
           grid-dense family (mkscenes.py dense N: boxes in many penumbrae);
  png      writing a 512x512 frame as PNG (senko-emu's output_cpu_ms);
  profile  where a whole run's instructions (callgrind) and time (perf
           cpu-clock) go, fig7d and grid-dense 256 (when valgrind / perf are
           there; BENCH_PROFILE=0 skips it);
  link     the link's figures, from tools/bench_link.sh when it exists.
Writes BUILD/bench.json, BUILD/bench.md (tables for docs/benchmarks.md) and
docs/bench-scaling.png (time and memory against N).
"""
import json
import os
import re
import statistics
import struct
import subprocess
import sys
import tempfile
import time
import zlib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bench_proc  # noqa: E402

BUILD = sys.argv[1] if len(sys.argv) > 1 else "build"
EMU = os.path.join(BUILD, "senko-emu")
REF = os.path.join(BUILD, "senko-ref")
LIMIT = 49152
RUNS = int(os.environ.get("BENCH_RUNS", "5"))
WHOLE_RUNS = int(os.environ.get("BENCH_WHOLE_RUNS", "9"))
DENSE_NS = (1, 4, 16, 64, 144, 256)
TMP = tempfile.mkdtemp(prefix="senko-bench-")
T0 = time.time()


def log(msg):
    print(msg, flush=True)


def run_emu(scene, core=LIMIT, out=None, extra=()):
    stats = os.path.join(TMP, "stats.json")
    cmd = [EMU, scene] + list(bench_proc.EMU_CPU or []) + ["--core-words", str(core), "--stats", stats] + \
        list(extra)
    if out:
        cmd += ["-o", out]
    p = subprocess.run(cmd, capture_output=True, text=True)
    st = None
    if p.returncode == 0:
        with open(stats) as f:
            st = json.load(f)
    return p.returncode, st, p.stderr


def run_ref(scene, out=None):
    stats = os.path.join(TMP, "ref.json")
    cmd = [REF, scene, "--stats", stats] + (["-o", out] if out else [])
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        return None
    with open(stats) as f:
        return json.load(f)


def same_file(a, b):
    with open(a, "rb") as fa, open(b, "rb") as fb:
        return fa.read() == fb.read()


def min_core(scene, ref_png, st):
    """Smallest core (words) that renders the identical picture, the stack
    reservation included and cut to what that run needs (the default 4096
    words is a safe margin, not a need).  A smaller core makes the shadow
    code give up its caches for the exact per-point tests, which nest
    deeper, so at each size the stack starts at the 48 kW run's peak and
    grows while the run stops on a stack overflow.  Returns (core, stack,
    what decided the minimum)."""
    out = os.path.join(TMP, "min.png")
    base = max(64, (st.get("stack_words_peak") or 1024))

    def attempt(core):
        """(renders identically, stack used, why not)"""
        stack = base
        while True:
            if stack + 2 >= core:
                return False, stack, "no room for the stack"
            rc, _, err = run_emu(scene, core, out, ["--stack-words", str(stack)])
            if rc == 0:
                return same_file(out, ref_png), stack, "" if same_file(out, ref_png) else "picture differs"
            if "stack overflow" in err and stack < 8192:
                stack += 32
                continue
            m = re.search(r"core exhausted: (.*?) needs", err)
            lines = err.strip().splitlines()
            return False, stack, m.group(1) if m else (lines[-1] if lines else "exit %d" % rc)

    ok, stack, why = attempt(LIMIT)
    if not ok:
        return LIMIT, stack, why
    hi, hi_stack = LIMIT, stack
    need = base + (st.get("heap_words_peak") or 0)
    lo = max(base + 2, need - 1024)        # hi renders; search (lo, hi]
    while lo > base + 2:
        ok, _, _ = attempt(lo)
        if not ok:
            break
        lo = max(base + 2, lo - 4096)
    why = ""
    while hi - lo > 1:
        mid = (lo + hi) // 2
        ok, stack, w = attempt(mid)
        if ok:
            hi, hi_stack = mid, stack
        else:
            lo, why = mid, w
    return hi, hi_stack, why


def scenes():
    d = "scenes"
    return sorted(os.path.join(d, f) for f in os.listdir(d) if f.endswith(".scn"))


def grid_scene(n):
    path = os.path.join(TMP, "grid%d.scn" % n)
    subprocess.run([sys.executable, "tools/mkscenes.py", "grid", str(n), path], check=True)
    return path


def median_times(scene, runs):
    r, p1, p2 = [], [], []
    st = None
    for _ in range(runs):
        rc, st, err = run_emu(scene)
        if rc != 0:
            return None
        r.append(st.get("render_ms", 0))
        p1.append(st.get("pass1_ms", 0))
        p2.append(st.get("pass2_ms", 0))
    return {"render_ms": statistics.median(r), "pass1_ms": statistics.median(p1),
            "pass2_ms": statistics.median(p2), "stats": st}


def breakdown(st):
    return {k: v for k, v in st.items() if k.startswith("core_") and k not in ("core_words_limit",)}


# ---------------------------------------------------------------- memory
def bench_memory():
    rows = []
    for sc in scenes():
        png = os.path.join(TMP, "full.png")
        rc, st, err = run_emu(sc, LIMIT, png)
        if rc != 0:
            rows.append({"scene": sc, "error": err.strip()[-200:]})
            log("  %-24s FAILED at 48 kW: %s" % (os.path.basename(sc), err.strip()[-120:]))
            continue
        mn, stack, why = min_core(sc, png, st)
        row = {"scene": os.path.basename(sc), "core_words_peak": st.get("core_words_peak"),
               "stack_words_peak": st.get("stack_words_peak"), "breakdown": breakdown(st),
               "min_core_words": mn, "min_stack_words": stack, "decided_by": why}
        rows.append(row)
        log("  %-16s peak %6d words (stack %5d)  smallest core %6d words with a %d-word stack, decided by: %s" % (
            row["scene"], row["core_words_peak"] or -1, row["stack_words_peak"] or -1, mn, stack, why))
        b = row["breakdown"]
        log("  %-16s   at the peak: scene %s, lamp %s (shadow polyhedra %s), frame %s (loops %s), scan line %s" % (
            "", b.get("core_scene_words"), b.get("core_lamp_words"), b.get("core_poly_words"),
            b.get("core_frame_words"), b.get("core_loops_words"), b.get("core_line_words")))
    return rows


# ---------------------------------------------------------------- scaling
def bench_scaling():
    rows = []
    ns = [1, 4, 16, 64, 256]
    last_ok = None
    for n in ns:
        sc = grid_scene(n)
        t = median_times(sc, 3)
        if t is None:
            rc, _, err = run_emu(sc)
            rows.append({"n": n, "fits": False, "error": err.strip()[-200:]})
            log("  N=%-5d does not fit in 48 kW: %s" % (n, err.strip()[-120:]))
            break
        st = t["stats"]
        rows.append({"n": n, "fits": True, "core_words_peak": st.get("core_words_peak"),
                     "render_ms": t["render_ms"], "pass1_ms": t["pass1_ms"], "pass2_ms": t["pass2_ms"],
                     "pixels_penumbra": st.get("pixels_penumbra")})
        log("  N=%-5d peak %6d words  frame %8.1f ms (pass1 %.1f, pass2 %.1f)" % (
            n, st.get("core_words_peak", -1), t["render_ms"], t["pass1_ms"], t["pass2_ms"]))
        last_ok = n
    # the largest N that fits: grow, then bisect
    largest = None
    if last_ok == ns[-1]:
        lo, hi = last_ok, None
        n = last_ok * 2
        while n <= 16384 and time.time() - T0 < 300:
            rc, st, err = run_emu(grid_scene(n))
            if rc == 0:
                lo = n
                rows.append({"n": n, "fits": True, "core_words_peak": st.get("core_words_peak"),
                             "render_ms": st.get("render_ms"), "pass1_ms": st.get("pass1_ms"),
                             "pass2_ms": st.get("pass2_ms")})
                log("  N=%-5d peak %6d words  frame %8.1f ms" % (n, st.get("core_words_peak", -1), st.get("render_ms", -1)))
                n *= 2
            else:
                hi = n
                break
        if hi:
            while hi - lo > 1 and time.time() - T0 < 400:
                mid = (lo + hi) // 2
                rc, _, _ = run_emu(grid_scene(mid))
                if rc == 0:
                    lo = mid
                else:
                    hi = mid
        largest = lo
        log("  largest grid that fits in 48 kW: N = %d" % largest)
    return rows, largest


# ---------------------------------------------------------------- speed
def bench_speed():
    rows = []
    for sc in scenes():
        t = median_times(sc, RUNS)
        if t is None:
            continue
        refs = []
        for _ in range(3 if os.path.exists(REF) else 0):
            st = run_ref(sc)
            if st:
                refs.append(st.get("render_ms", 0))
        ref_ms = statistics.median(refs) if refs else None
        row = {"scene": os.path.basename(sc), "render_ms": t["render_ms"], "pass1_ms": t["pass1_ms"],
               "pass2_ms": t["pass2_ms"], "ref_ms": ref_ms,
               "speedup_vs_ref": (ref_ms / t["render_ms"]) if ref_ms and t["render_ms"] else None}
        rows.append(row)
        log("  %-16s frame %8.1f ms (pass1 %6.1f, pass2 %7.1f)  senko-ref %s  ratio %s" % (
            row["scene"], t["render_ms"], t["pass1_ms"], t["pass2_ms"],
            "%.1f ms" % ref_ms if ref_ms else "-",
            "%.1fx" % row["speedup_vs_ref"] if row["speedup_vs_ref"] else "-"))
    return rows


# ---------------------------------------------------------------- whole process
def dense_scene(n):
    path = os.path.join(TMP, "dense%d.scn" % n)
    if not os.path.exists(path):
        subprocess.run([sys.executable, "tools/mkscenes.py", "dense", str(n), path], check=True)
    return path


def whole_row(name, scene, runs, ref_runs=True):
    """scene to PNG, senko-emu against senko-ref, paired."""
    a = bench_proc.emu_cmd(EMU, scene, os.path.join(TMP, "whole.png"))
    b = [REF, scene, "-o", os.path.join(TMP, "whole-ref.png")] if ref_runs and os.path.exists(REF) else None
    r = bench_proc.paired(a, b, runs)
    r["scene"] = name
    rc, st, _ = run_emu(scene, LIMIT, None)
    if st:
        r["core_words_peak"] = st.get("core_words_peak")
        r["render_ms"] = st.get("render_ms")
        r["pixels_penumbra"] = st.get("pixels_penumbra")
    log("  %-14s whole process %7.1f ms cpu (wall %7.1f, min %7.1f)  senko-ref %s  ratio %s  core %s" % (
        name, r["cpu_ms"], r["wall_ms"], r["cpu_ms_min"],
        "%.0f ms" % r["ref_cpu_ms"] if "ref_cpu_ms" in r else "-",
        "%.1fx" % r["ratio"] if "ratio" in r else "-", r.get("core_words_peak")))
    return r


def bench_whole():
    rows = [whole_row("fig7d", "scenes/fig7d.scn", WHOLE_RUNS)]
    for n in DENSE_NS:
        rows.append(whole_row("dense%d" % n, dense_scene(n), WHOLE_RUNS if n < 144 else max(5, WHOLE_RUNS // 2)))
    return rows


def bench_png():
    """PNG writing of 512x512 frames, CPU time inside senko-emu (median)."""
    rows = []
    for name, scene in (("fig7d", "scenes/fig7d.scn"), ("office30", "scenes/office30.scn"),
                        ("dense256", dense_scene(256))):
        cpu, wall, size = [], [], 0
        out = os.path.join(TMP, "png.png")
        for _ in range(RUNS):
            rc, st, _ = run_emu(scene, LIMIT, out)
            if st:
                cpu.append(st.get("output_cpu_ms", 0))
                wall.append(st.get("output_ms", 0))
                size = os.path.getsize(out)
        if not cpu:
            continue
        row = {"scene": name, "cpu_ms": statistics.median(cpu), "wall_ms": statistics.median(wall),
               "bytes": size, "raw_bytes": 512 * 512 * 3}
        rows.append(row)
        log("  %-10s PNG %6.2f ms cpu (wall %6.2f)  %7d bytes (raw %d, %.1fx)" % (
            name, row["cpu_ms"], row["wall_ms"], size, row["raw_bytes"], row["raw_bytes"] / max(size, 1)))
    return rows


def bench_profile():
    if os.environ.get("BENCH_PROFILE", "1") == "0":
        return None
    have_vg = subprocess.run(["sh", "-c", "command -v valgrind && command -v callgrind_annotate"],
                             capture_output=True).returncode == 0
    have_perf = subprocess.run(["sh", "-c", "command -v perf"], capture_output=True).returncode == 0
    res = {}
    wd = bench_proc.tmpdir()
    for name, scene, prun in (("fig7d", "scenes/fig7d.scn", 20), ("dense256", dense_scene(256), 4)):
        cmd = bench_proc.emu_cmd(EMU, scene, os.path.join(TMP, "prof.png"))
        ent = {}
        if have_vg:
            cg = bench_proc.profile_callgrind(cmd, wd)
            if cg:
                ent["callgrind_total"], ent["callgrind"] = cg
                log("  %-9s callgrind: %.1f M instructions, whole process" % (name, cg[0] / 1e6))
        if have_perf:
            pf = bench_proc.profile_perf(cmd, prun, wd)
            if pf:
                ent["perf_samples"], ent["perf"] = pf
                log("  %-9s perf cpu-clock: %d sampled symbols over %d runs" % (name, pf[0], prun))
        res[name] = ent
    return res


# ---------------------------------------------------------------- link
def bench_link():
    sh = "tools/bench_link.sh"
    if not os.path.exists(sh):
        log("  (no link yet)")
        return None
    out = os.path.join(TMP, "link.json")
    p = subprocess.run(["sh", sh, BUILD, out], text=True, stdout=subprocess.PIPE)
    log(p.stdout.rstrip())
    if p.returncode != 0 or not os.path.exists(out):
        log("  link benchmark failed (exit %d)" % p.returncode)
        return None
    with open(out) as f:
        js = json.load(f)
    js["report_markdown"] = "\n".join(l for l in p.stdout.splitlines()
                                      if l.startswith("|") or l.startswith("measured") or not l.strip())
    return js


# ---------------------------------------------------------------- plot
def png_write(path, w, h, px):
    raw = b"".join(b"\x00" + bytes(px[y * w * 3:(y + 1) * w * 3]) for y in range(h))
    def chunk(t, d):
        c = struct.pack(">I", len(d)) + t + d
        return c + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)
    data = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
    data += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(data)


# A 3x5 pixel font for the plot's labels (digits, a few letters).
FONT = {
    "0": "111101101101111", "1": "010110010010111", "2": "111001111100111",
    "3": "111001111001111", "4": "101101111001001", "5": "111100111001111",
    "6": "111100111101111", "7": "111001001010010", "8": "111101111101111",
    "9": "111101111001111", "k": "100101110101101", "m": "000111111101101",
    "s": "000111100011110", "N": "101111111111101", "W": "101101111111101",
    "w": "000101101111111", "o": "000111101101111", "r": "000111100100100",
    "d": "001001111101111", "e": "000111111100111", "c": "000111100100111",
    "t": "010111010010011", "i": "010000010010010", "f": "011010111010010",
    "a": "000011101101111", "l": "010010010010011", "b": "100100111101111",
    "x": "000101010101101", "p": "000111101111100", "h": "100100111101101",
    "n": "000110101101101", "u": "000101101101111", "g": "000111101111001",
    "y": "000101111001111", "(": "001010010010001", ")": "100010010010100",
    " ": "000000000000000", ".": "000000000000010", "=": "000111000111000",
    ",": "000000000010100", "/": "001001010100100", "-": "000000111000000",
    "M": "101111111101101", "T": "111010010010010", "A": "010101111101101",
    "C": "111100100100111", "E": "111100111100111", "I": "111010010010111",
    "L": "100100100100111", "O": "111101101101111", "R": "110101110101101",
    "S": "111100111001111", "B": "110101110101110", "D": "110101101101110",
    "P": "111101111100100", "G": "111100101101111", "U": "101101101101111",
}


def plot(rows, path):
    """Two log-log panels with labelled axes: frame time (ms) and core peak
    (words, with the 48 kW limit dotted) against the number of boxes N."""
    import math
    pts = [r for r in rows if r.get("fits") and r.get("render_ms") and r.get("core_words_peak")]
    if len(pts) < 2:
        return
    W, H = 720, 320
    px = bytearray([255] * W * H * 3)

    def put(x, y, c):
        if 0 <= x < W and 0 <= y < H:
            px[(y * W + x) * 3:(y * W + x) * 3 + 3] = bytes(c)

    def line(x0, y0, x1, y1, c, dots=False):
        n = max(abs(x1 - x0), abs(y1 - y0), 1)
        for k in range(n + 1):
            if not dots or k % 4 < 2:
                put(round(x0 + (x1 - x0) * k / n), round(y0 + (y1 - y0) * k / n), c)

    def text(x, y, s, c=(0, 0, 0), sc=2, right=False):
        if right:
            x -= len(s) * 4 * sc
        for ch in s:
            g = FONT.get(ch, FONT[" "])
            for k, bit in enumerate(g):
                if bit == "1":
                    for dx in range(sc):
                        for dy in range(sc):
                            put(x + (k % 3) * sc + dx, y + (k // 3) * sc + dy, c)
            x += 4 * sc

    def label(v):
        return ("%dk" % round(v / 1000)) if v >= 10000 else ("%g" % float("%.2g" % v))

    panels = ((0, "render_ms", (200, 40, 40), "frame time ms"),
              (1, "core_words_peak", (40, 80, 200), "core peak words"))
    for panel, key, col, title in panels:
        x0, x1 = panel * W // 2 + 70, (panel + 1) * W // 2 - 20
        y0, y1 = H - 50, 30
        line(x0, y0, x1, y0, (0, 0, 0))
        line(x0, y0, x0, y1, (0, 0, 0))
        xs = [math.log(r["n"]) for r in pts]
        vals = [max(r[key], 1e-3) for r in pts] + ([LIMIT] if key == "core_words_peak" else [])
        ya, yb = math.log(min(vals)), math.log(max(vals))
        xa, xb = min(xs), max(xs)
        sx = lambda v: round(x0 + (v - xa) / ((xb - xa) or 1) * (x1 - x0))
        sy = lambda v: round(y0 - (v - ya) / ((yb - ya) or 1) * (y0 - y1))
        text((x0 + x1) // 2 - len(title) * 4, 8, title, col)
        text((x0 + x1) // 2 - 36, H - 18, "boxes N", (0, 0, 0))
        for r in pts:  # x ticks at each N
            x = sx(math.log(r["n"]))
            line(x, y0, x, y0 + 4, (0, 0, 0))
            text(x - len(str(r["n"])) * 4 + 2, y0 + 8, str(r["n"]), (0, 0, 0))
        used = []
        for v in [10 ** e for e in range(-2, 7) if min(vals) < 10 ** e < max(vals)] + [min(vals), max(vals)]:
            y = sy(math.log(v))
            if any(abs(y - u) < 14 for u in used):
                continue
            used.append(y)
            line(x0 - 4, y, x0, y, (0, 0, 0))
            text(x0 - 6, y - 5, label(v), (0, 0, 0), right=True)
        prev = None
        for r in pts:
            p = (sx(math.log(r["n"])), sy(math.log(max(r[key], 1e-3))))
            for dx in range(-2, 3):
                for dy in range(-2, 3):
                    put(p[0] + dx, p[1] + dy, col)
            if prev:
                line(prev[0], prev[1], p[0], p[1], col)
            prev = p
        if key == "core_words_peak":
            yl = sy(math.log(LIMIT))
            line(x0, yl, x1, yl, (120, 120, 120), dots=True)
            text(x0 + 8, yl + 6, "48 kW limit", (120, 120, 120))
    png_write(path, W, H, px)


def markdown(report):
    """Tables for docs/benchmarks.md (BUILD/bench.md)."""
    L = []
    m = report["machine"]
    L.append("Measured %s on %s (%d cores, %s) by `make bench`.\n" % (report["date"], m["cpu"], m["nproc"], m["uname"]))
    L.append("### Memory against the 48 kW limit (16-bit words, stack included)\n")
    L.append("| scene | peak at 48 kW | stack | scene | lamp (polyhedra) | frame (loops) | scan line | smallest core | with stack | decided by |")
    L.append("|---|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    for r in report["memory"]:
        if "error" in r:
            L.append("| %s | fails: %s |" % (r["scene"], r["error"][-80:]))
            continue
        b = r["breakdown"]
        L.append("| %s | %s | %s | %s | %s (%s) | %s (%s) | %s | %s | %s | %s |" % (
            r["scene"], r["core_words_peak"], r["stack_words_peak"], b.get("core_scene_words"),
            b.get("core_lamp_words"), b.get("core_poly_words"), b.get("core_frame_words"),
            b.get("core_loops_words"), b.get("core_line_words"), r["min_core_words"],
            r["min_stack_words"], r["decided_by"]))
    L.append("\n### Scaling: a grid of N boxes under two lamps\n")
    L.append("| N | core peak | frame ms | pass 1 ms | pass 2 ms |")
    L.append("|---:|---:|---:|---:|---:|")
    for r in report["scaling"]:
        if r.get("fits"):
            L.append("| %d | %s | %.1f | %.1f | %.1f |" % (r["n"], r["core_words_peak"], r["render_ms"] or 0,
                                                      r.get("pass1_ms") or 0, r.get("pass2_ms") or 0))
        else:
            L.append("| %d | does not fit | | | |" % r["n"])
    L.append("\nLargest grid that fits in 48 kW: N = %s.\n" % report.get("largest_grid_in_48kw"))
    L.append("### Speed (median of %d runs; senko-ref median of 3; single-threaded both)\n" % RUNS)
    L.append("| scene | frame ms | pass 1 ms | pass 2 ms | senko-ref ms | senko-ref / senko |")
    L.append("|---|---:|---:|---:|---:|---:|")
    for r in report["speed"]:
        L.append("| %s | %.1f | %.1f | %.1f | %s | %s |" % (
            r["scene"], r["render_ms"], r["pass1_ms"], r["pass2_ms"],
            "%.1f" % r["ref_ms"] if r["ref_ms"] else "-",
            "%.1fx" % r["speedup_vs_ref"] if r["speedup_vs_ref"] else "-"))
    acc = os.path.join(BUILD, "accuracy.json")
    if os.path.exists(acc):
        L.append("\n### Accuracy against senko-ref (from the last `make test`, %s)\n" % acc)
        L.append("| scene | mode | pixels within 1 level | > 8 off outside the edge mask | worst level outside | probe worst relative error |")
        L.append("|---|---|---:|---:|---:|---:|")
        for r in json.load(open(acc)):
            L.append("| %s | %s | %.3f%% | %d | %d | %.1e |" % (r["scene"], r["mode"], 100 * r["within1"],
                     r["off8_outside_mask"], r["worst_level"], r["probe_worst_rel"]))
    if report.get("link") and report["link"].get("report_markdown"):
        L.append("\n### Link (tools/bench_link.sh, 127.0.0.1)\n")
        L.append(report["link"]["report_markdown"].strip())
    t = report["targets"]
    L.append("\n### Targets\n")
    L.append("| target | measured |")
    L.append("|---|---|")
    for k, v in t.items():
        L.append("| %s | %s |" % (k, ("%.2f" % v) if isinstance(v, float) else v))
    return "\n".join(L) + "\n"


def target_verdict(v, bound, op):
    if v is None:
        return "not measured"
    return "met" if (v <= bound if op == "<=" else v >= bound) else "not met"


def markdown_whole(report):
    L = []
    L.append("\n### Whole process, scene to PNG (CPU time, median of %d; senko-ref paired)\n" % WHOLE_RUNS)
    L.append("Command: `senko-emu SCENE%s -o x.png` against `senko-ref SCENE -o y.png`, run in turn; "
             "CPU time is user + system of the whole process (start-up, reading, both passes, "
             "the PNG, exit).\n" % ((" " + " ".join(bench_proc.EMU_CPU)) if bench_proc.EMU_CPU else ""))
    L.append("| scene | senko ms | wall ms | senko-ref ms | senko-ref / senko | render wall ms (in the machine) | core peak | penumbra pixels |")
    L.append("|---|---:|---:|---:|---:|---:|---:|---:|")
    for r in report["whole"]:
        L.append("| %s | %.1f | %.1f | %s | %s | %s | %s | %s |" % (
            r["scene"], r["cpu_ms"], r["wall_ms"],
            "%.0f" % r["ref_cpu_ms"] if "ref_cpu_ms" in r else "-",
            "%.1fx" % r["ratio"] if "ratio" in r else "-",
            "%.1f" % r["render_ms"] if r.get("render_ms") is not None else "-",
            r.get("core_words_peak", "-"), r.get("pixels_penumbra", "-")))
    L.append("\n### PNG writing (512x512 RGB, inside senko-emu, CPU time median of %d)\n" % RUNS)
    L.append("| frame | ms | wall ms | bytes | raw / PNG |")
    L.append("|---|---:|---:|---:|---:|")
    for r in report["png"]:
        L.append("| %s | %.2f | %.2f | %d | %.1fx |" % (r["scene"], r["cpu_ms"], r["wall_ms"], r["bytes"],
                                                    r["raw_bytes"] / max(r["bytes"], 1)))
    prof = report.get("profile") or {}
    for name, ent in prof.items():
        if ent.get("callgrind"):
            L.append("\n### %s, whole process: instructions by part (callgrind, %.1f M)\n" % (
                name, ent["callgrind_total"] / 1e6))
            L.append("| part | M instructions | share |")
            L.append("|---|---:|---:|")
            for k, v in ent["callgrind"]:
                if v >= ent["callgrind_total"] * 0.002:
                    L.append("| %s | %.1f | %.1f%% |" % (k, v / 1e6, 100.0 * v / ent["callgrind_total"]))
        if ent.get("perf"):
            L.append("\n### %s, whole process: time by part (perf cpu-clock samples)\n" % name)
            L.append("| part | share of the time |")
            L.append("|---|---:|")
            for k, v in ent["perf"]:
                if v >= 0.2:
                    L.append("| %s | %.1f%% |" % (k, v))
    L.append("\n### Targets (issue \"Speed as users run it\")\n")
    L.append("| target | measured | bound | |")
    L.append("|---|---:|---:|---|")
    for name, v, bound, op in report["targets_whole"]:
        L.append("| %s | %s | %s %s | %s |" % (name, ("%.2f" % v) if isinstance(v, float) else v, op, bound,
                                            target_verdict(v, bound, op)))
    return "\n".join(L) + "\n"


def main():
    if not os.path.exists(EMU):
        sys.exit("bench: %s is missing; run make first" % EMU)
    report = {"machine": {"nproc": os.cpu_count(), "uname": " ".join(os.uname()),
                          "cpu": next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo")
                                       if l.startswith("model name")), "?")},
              "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())}
    bench_proc.init(EMU)
    log("senko benchmarks on %s (%d cores)" % (report["machine"]["cpu"], report["machine"]["nproc"]))
    log("\nMemory against the 48 kW limit (words of 16 bits, stack included):")
    report["memory"] = bench_memory()
    log("\nScaling: a grid of N boxes under two lamps:")
    report["scaling"], report["largest_grid_in_48kw"] = bench_scaling()
    log("\nSpeed (median of %d runs; senko-ref median of 3, single-threaded both):" % RUNS)
    report["speed"] = bench_speed()
    log("\nWhole process, scene to PNG (CPU time median%s; senko-ref's whole run paired):" % (
        ", " + " ".join(bench_proc.EMU_CPU) if bench_proc.EMU_CPU else ""))
    report["whole"] = bench_whole()
    log("\nPNG writing (512x512, inside senko-emu):")
    report["png"] = bench_png()
    log("\nWhere whole runs go (callgrind, perf cpu-clock):")
    report["profile"] = bench_profile()
    log("\nLink:")
    report["link"] = bench_link()
    sc = report["scaling"]
    t16 = next((r["render_ms"] for r in sc if r.get("n") == 16 and r.get("fits")), None)
    t256 = next((r["render_ms"] for r in sc if r.get("n") == 256 and r.get("fits")), None)
    report["targets"] = {
        "all_scenes_within_48kw": all(r.get("core_words_peak") and r["core_words_peak"] <= LIMIT for r in report["memory"]),
        "fig7abc_within_16kw": all(r.get("min_core_words", 1 << 30) <= 16384 for r in report["memory"]
                                   if r.get("scene", "").startswith(("fig7a", "fig7b", "fig7c"))),
        "grid256_within_48kw": any(r.get("n") == 256 and r.get("fits") for r in sc),
        "time256_over_time16": (t256 / t16) if t16 and t256 else None,
        "fig7d_ms": next((r["render_ms"] for r in report["speed"] if r["scene"] == "fig7d.scn"), None),
        "fig7d_speedup_vs_ref": next((r["speedup_vs_ref"] for r in report["speed"] if r["scene"] == "fig7d.scn"), None),
    }
    wh = {r["scene"]: r for r in report["whole"]}
    png = {r["scene"]: r for r in report["png"]}
    d16, d256 = wh.get("dense16"), wh.get("dense256")
    report["targets_whole"] = [
        # (name, measured, bound, "<=" or ">=")
        ("fig7d, scene to PNG, ms", wh["fig7d"]["cpu_ms"], 20, "<="),
        ("grid-dense 256, scene to PNG, ms", d256["cpu_ms"] if d256 else None, 150, "<="),
        ("grid-dense time(256) / time(16)", d256["cpu_ms"] / d16["cpu_ms"] if d16 and d256 else None, 10, "<="),
        ("grid-dense 256, core peak words (48 kW = 49152)", d256.get("core_words_peak") if d256 else None, LIMIT, "<="),
        ("PNG writing of a 512x512 frame (fig7d), ms", png["fig7d"]["cpu_ms"] if "fig7d" in png else None, 3, "<="),
        ("fig7d, senko-ref / senko, whole process", wh["fig7d"].get("ratio"), 15, ">="),
        ("grid-dense 256, senko-ref / senko, whole process", d256.get("ratio") if d256 else None, 15, ">="),
    ]
    log("\nTargets:")
    for k, v in report["targets"].items():
        log("  %-28s %s" % (k, ("%.2f" % v) if isinstance(v, float) else v))
    log("\nTargets (issue \"Speed as users run it\", whole process, CPU time medians):")
    for name, v, bound, op in report["targets_whole"]:
        log("  %-52s %10s   %s %s   %s" % (name, ("%.2f" % v) if isinstance(v, float) else v, op, bound,
                                          target_verdict(v, bound, op)))
    report["bench_seconds"] = round(time.time() - T0, 1)
    with open(os.path.join(BUILD, "bench.json"), "w") as f:
        json.dump(report, f, indent=1)
    plot(report["scaling"], "docs/bench-scaling.png")
    with open(os.path.join(BUILD, "bench.md"), "w") as f:
        f.write(markdown(report))
        f.write(markdown_whole(report))
    log("\nwrote %s/bench.json, %s/bench.md and docs/bench-scaling.png in %.0f s" % (BUILD, BUILD, time.time() - T0))


if __name__ == "__main__":
    main()
