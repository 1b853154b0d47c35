#!/usr/bin/env python3
"""bench_m68k.py BUILD -- the 68020's part of `make bench`.

Runs the firmware image (build/senko-fw.elf) on the emulated 68020 and the
same sources on the host CPU, on this machine, in one run:
  equality  every shipped scene, both shadings, span and --per-pixel: the
            frames must be byte-identical between --cpu m68020 and --cpu
            host, and so must the counters (everything in --stats but
            memory, time and the 68020's own figures);
  memory    per scene on the 68020, the words of core at the peak: image
            (of which code: resident and the overlay in use), stack, data;
  speed     fig7d on the emulated 68020: host CPU seconds of the whole
            command beside --cpu host's, the 68020 instructions, the
            estimated time on a 1984 68020 (docs/machine.md), and the
            instructions of every scene per phase;
  grid      the largest tools/mkscenes.py grid that still fits in 48 kW on
            the 68020, image included (binary search on whole renders).
Runs two at a time (BENCH_JOBS): the machine has two cores.  Writes
BUILD/bench-m68k.json and BUILD/bench-m68k.md.  BENCH_M68K_QUICK=1 takes
the span runs of fig7a and fig7d only.
"""
import concurrent.futures as cf
import json
import os
import subprocess
import sys
import tempfile
import time

BUILD = sys.argv[1] if len(sys.argv) > 1 else "build"
EMU = os.path.join(BUILD, "senko-emu")
TMP = tempfile.mkdtemp(prefix="senko-bench68-")
JOBS = int(os.environ.get("BENCH_JOBS", "2"))
QUICK = os.environ.get("BENCH_M68K_QUICK") == "1"
LIMIT = 49152
MEM_TIME = {"core_words_peak", "stack_words_peak", "stack_words_limit", "heap_words_peak",
            "heap_words_limit", "heap_words_touched", "core_scene_words", "core_lamp_words",
            "core_frame_words", "core_line_words", "core_poly_words", "core_loops_words",
            "render_ms", "read_ms", "prepare_ms", "pass1_ms", "pass2_ms", "probe_ms", "phase_ms",
            "output_ms", "output_cpu_ms", "cpu"}
MEM_KEYS = {str(k) for k in list(range(7, 14)) + [21, 22]}


def log(msg):
    print(msg, flush=True)


def run(scene, cpu, extra=(), out=True, tag=""):
    """One senko-emu run; returns (exit code, stats, frame path, cpu seconds, stderr)."""
    base = os.path.join(TMP, "%s-%s%s" % (os.path.basename(scene), cpu, tag))
    cmd = [EMU, scene, "--cpu", cpu, "--stats", base + ".json"] + list(extra)
    if out:
        cmd += ["-o", base + ".ppm"]
    t0 = time.time()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    _, err = p.communicate()
    wall = time.time() - t0
    try:
        st = json.load(open(base + ".json"))
    except (OSError, ValueError):
        st = {}
    return p.returncode, st, base + ".ppm", wall, err


def cpu_time(cmd):
    """CPU seconds of one whole command (user + system of the child)."""
    pid = os.fork()
    if pid == 0:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        os.execv(cmd[0], cmd)
    _, status, ru = os.wait4(pid, 0)
    return ru.ru_utime + ru.ru_stime, os.waitstatus_to_exitcode(status)


def same_stats(a, b):
    bad = []
    for k, v in a.items():
        if k in MEM_TIME:
            continue
        w = b.get(k)
        if k == "measurements":
            v = {x: y for x, y in v.items() if x not in MEM_KEYS}
            w = {x: y for x, y in (w or {}).items() if x not in MEM_KEYS}
        if v != w:
            bad.append(k)
    return bad


def equality():
    scenes = sorted(f for f in os.listdir("scenes") if f.endswith(".scn"))
    runs = []
    for s in scenes:
        for sh in ("exact", "paper"):
            for pp in ((), ("--per-pixel",)):
                if QUICK and (pp or s not in ("fig7a.scn", "fig7d.scn") or sh == "paper"):
                    continue
                runs.append((s, sh, pp))

    def one(r):
        s, sh, pp = r
        tag = "-%s%s" % (sh, "-pp" if pp else "")
        extra = ["--shading", sh] + list(pp)
        rc_h, st_h, f_h, w_h, _ = run(os.path.join("scenes", s), "host", extra, tag=tag)
        rc_m, st_m, f_m, w_m, err = run(os.path.join("scenes", s), "m68020", extra, tag=tag)
        same = rc_h == rc_m == 0 and open(f_h, "rb").read() == open(f_m, "rb").read()
        return {"scene": s[:-4], "shading": sh, "per_pixel": bool(pp), "exit": rc_m,
                "frames_identical": same, "stats_differ": same_stats(st_h, st_m),
                "m68020": {k: st_m.get(k) for k in ("image_words", "code_words", "resident_code_words",
                                                    "overlay_words", "stack_words_peak",
                                                    "heap_words_peak", "core_words_peak", "insns",
                                                    "phase_insns", "m68020_est_ms", "overlays",
                                                    "overlay_loads")},
                "wall_s": round(w_m, 1), "err": err.strip().splitlines()[-1:] if rc_m else []}

    out = []
    with cf.ThreadPoolExecutor(JOBS) as ex:
        for r in ex.map(one, runs):
            log("  %-9s %-5s %-4s %s  %s insns, peak %s words, %.0f s" %
                (r["scene"], r["shading"], "pp" if r["per_pixel"] else "span",
                 "identical" if r["frames_identical"] and not r["stats_differ"] else
                 "DIFFER %s" % r["stats_differ"], r["m68020"]["insns"],
                 r["m68020"]["core_words_peak"], r["wall_s"]))
            out.append(r)
    return out


def speed():
    """fig7d whole command, CPU seconds: the 68020 and the host CPU, paired."""
    scene = "scenes/fig7d.scn"
    a = [EMU, scene, "--cpu", "m68020", "-o", os.path.join(TMP, "s68.ppm")]
    b = [EMU, scene, "--cpu", "host", "-o", os.path.join(TMP, "sh.ppm")]
    ta, tb = [], []
    for _ in range(3):
        ta.append(cpu_time(a)[0])
        tb.append(cpu_time(b)[0])
    ta.sort()
    tb.sort()
    rc, st, _, _, _ = run(scene, "m68020")
    return {"m68020_cpu_s": ta[1], "host_cpu_s": tb[1], "ratio": ta[1] / tb[1] if tb[1] else 0,
            "runs": 3, "insns": st.get("insns"), "m68020_est_ms": st.get("m68020_est_ms"),
            "mips_here": (st.get("insns") or 0) / ta[1] / 1e6 if ta[1] else 0}


def grid_fits(n):
    path = os.path.join(TMP, "grid%d.scn" % n)
    subprocess.run([sys.executable, "tools/mkscenes.py", "grid", str(n), path], check=True,
                   stdout=subprocess.DEVNULL)
    rc, st, _, _, err = run(path, "m68020", out=False, tag="-g%d" % n)
    return rc == 0, st, err


def grid():
    lo, hi = 1, 1024  # lo fits, hi does not (checked)
    ok, st_lo, _ = grid_fits(lo)
    if not ok:
        return {"largest": 0}
    ok, _, _ = grid_fits(hi)
    if ok:
        return {"largest": hi, "note": "the search's upper bound"}
    best = st_lo
    while hi - lo > 1:
        mid = (lo + hi) // 2
        ok, st, err = grid_fits(mid)
        log("  grid %d: %s" % (mid, "fits, peak %s" % st.get("core_words_peak") if ok else
                               "does not fit: %s" % (err.strip().splitlines() or [""])[-1]))
        if ok:
            lo, best = mid, st
        else:
            hi = mid
    return {"largest": lo, "peak": best.get("core_words_peak"), "insns": best.get("insns")}


def markdown(rep):
    md = ["## The 68020 (tools/bench_m68k.py, %s)\n" % time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())]
    eq = rep["equality"]
    n_ok = sum(1 for r in eq if r["frames_identical"] and not r["stats_differ"])
    md.append("Frames and counters identical between `--cpu m68020` and `--cpu host`: "
              "**%d of %d** runs (every shipped scene, both shadings, span and --per-pixel).\n"
              % (n_ok, len(eq)))
    md.append("| scene | image | of which code (resident + overlay) | stack | data | core peak | "
              "of 49,152 | 68020 instructions | est. 68020 @16.67 MHz |")
    md.append("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in eq:
        if r["per_pixel"] or r["shading"] != "exact":
            continue
        m = r["m68020"]
        md.append("| %s | %s | %s (%s + %s) | %s | %s | %s | %.1f%% | %s M | %.0f s |" % (
            r["scene"], m["image_words"], m["code_words"], m["resident_code_words"],
            (m["code_words"] or 0) - (m["resident_code_words"] or 0), m["stack_words_peak"],
            m["heap_words_peak"], m["core_words_peak"], 100.0 * (m["core_words_peak"] or 0) / LIMIT,
            round((m["insns"] or 0) / 1e6), (m["m68020_est_ms"] or 0) / 1000))
    sp = rep["speed"]
    md.append("\nfig7d, whole command, CPU seconds (median of 3, paired): 68020 %.2f s, host CPU "
              "%.3f s (%.0fx); %s M 68020 instructions, %.0f M/s here.\n" % (
                  sp["m68020_cpu_s"], sp["host_cpu_s"], sp["ratio"], round((sp["insns"] or 0) / 1e6),
                  sp["mips_here"]))
    g = rep["grid"]
    md.append("Largest `mkscenes.py grid N` that fits in 48 kW on the 68020, image included: "
              "**N = %s** (peak %s words).\n" % (g.get("largest"), g.get("peak")))
    return "\n".join(md) + "\n"


def main():
    for p in (EMU, os.path.join(BUILD, "senko-fw.elf")):
        if not os.path.exists(p):
            sys.exit("bench_m68k: %s is not built (make)" % p)
    log("bench_m68k: equality of the 68020 and the host CPU")
    rep = {"equality": equality()}
    log("bench_m68k: fig7d speed")
    rep["speed"] = speed()
    log("bench_m68k: the largest grid on the 68020")
    rep["grid"] = grid() if not QUICK else {"largest": None}
    json.dump(rep, open(os.path.join(BUILD, "bench-m68k.json"), "w"), indent=1)
    md = markdown(rep)
    open(os.path.join(BUILD, "bench-m68k.md"), "w").write(md)
    print(md)
    bad = [r for r in rep["equality"] if not r["frames_identical"] or r["stats_differ"]]
    if bad:
        log("bench_m68k: %d runs differ between the CPUs" % len(bad))
        sys.exit(1)


if __name__ == "__main__":
    main()
