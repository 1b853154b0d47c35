#!/usr/bin/env python3
"""bench_proc.py -- whole-process measurements for tools/bench.py.

Users time the whole command (`senko-emu SCENE -o x.png`: start-up, reading
the scene, both passes, writing the PNG, exit), so this does too:

  emu_cmd(...)      the command line of a senko-emu run as a user types it;
                    EMU_CPU is the one place that chooses the CPU (--cpu host
                    once senko-emu has that option: the host-compiled
                    firmware; the emulated 68020 is another figure);
  run_timed(cmd)    one run: wall seconds and CPU seconds (user + system,
                    the kernel's accounting of the finished child);
  paired(a, b, n)   a and b in turn, n times each (a warm-up of each first),
                    medians and the median of the pairwise ratios: pairing
                    keeps a ratio meaningful while the host's speed drifts;
  profile_*         where the instructions (callgrind) and the time (perf
                    cpu-clock samples) of whole runs go, by part.
The figures quoted are CPU-time medians: on a shared host wall time also
counts the waits for a core.
"""
import os
import re
import statistics
import subprocess
import tempfile
import time


def _emu_has_cpu_option(emu):
    try:
        out = subprocess.run([emu, "--help"], capture_output=True, text=True, timeout=10).stdout
    except (OSError, subprocess.SubprocessError):
        return False
    return "--cpu" in out


EMU_CPU = None  # set by init(): ["--cpu", "host"] or []


def init(emu):
    global EMU_CPU
    EMU_CPU = ["--cpu", "host"] if _emu_has_cpu_option(emu) else []
    return EMU_CPU


def emu_cmd(emu, scene, out, extra=()):
    return [emu, scene] + list(EMU_CPU or []) + ["-o", out] + list(extra)


_NULL = [(os.POSIX_SPAWN_OPEN, 0, os.devnull, os.O_RDONLY, 0),
         (os.POSIX_SPAWN_OPEN, 1, os.devnull, os.O_WRONLY, 0),
         (os.POSIX_SPAWN_OPEN, 2, os.devnull, os.O_WRONLY, 0)]


def run_timed(cmd):
    """(wall s, cpu s, exit status) of one run, output discarded."""
    t0 = time.perf_counter()
    pid = os.posix_spawn(cmd[0], cmd, os.environ, file_actions=_NULL)
    _, status, ru = os.wait4(pid, 0)
    wall = time.perf_counter() - t0
    return wall, ru.ru_utime + ru.ru_stime, os.waitstatus_to_exitcode(status)


def paired(a, b, runs):
    """a and b (b may be None) in turn; medians in ms and the median of the
    pairwise CPU-time ratios b / a."""
    for c in (a, b):
        if c:
            run_timed(c)
    ra, rb = [], []
    for _ in range(runs):
        ra.append(run_timed(a))
        if b:
            rb.append(run_timed(b))
    res = {"runs": runs,
           "cpu_ms": 1e3 * statistics.median(r[1] for r in ra),
           "cpu_ms_min": 1e3 * min(r[1] for r in ra),
           "wall_ms": 1e3 * statistics.median(r[0] for r in ra),
           "status": max(r[2] for r in ra)}
    if b:
        res["ref_cpu_ms"] = 1e3 * statistics.median(r[1] for r in rb)
        res["ref_wall_ms"] = 1e3 * statistics.median(r[0] for r in rb)
        res["ratio"] = statistics.median(y[1] / x[1] for x, y in zip(ra, rb) if x[1] > 0)
    return res


# ------------------------------------------------------------- profiles

def _part(name):
    """The part of a whole run a symbol (with its file or object) belongs to."""
    if "libz.so" in name or "libpng" in name or "link/img.c" in name or \
            re.search(r"\b(deflate|adler32|crc32|png_|fill_window|longest_match|compress_block|"
                      r"send_tree|build_tree|slide_hash|_tr_|pqdownheap|gen_bitlen|gen_codes|"
                      r"scan_tree|read_buf|bi_flush|zcalloc)", name):
        return "PNG (libpng, zlib)"
    if "ld-linux" in name or "/elf/" in name or "dl-" in name or "_dl_" in name:
        return "start-up (dynamic loader)"
    if "[kernel" in name or "[k]" in name:
        return "kernel (exec, page faults, files, exit)"
    m = re.search(r"(?:^|[/ ])firmware/(\w+)\.[ch]", name)
    if m:
        f = m.group(1)
        return {
            "shade": "pass 2: points, span interpolation, levels (shade.c)",
            "illum": "lamp kernel (illum.c)",
            "penumbra": "hidden parts of the lamp (penumbra.c)",
            "shadow": "shadow queries and runs (shadow.c, sections.c)",
            "sections": "shadow queries and runs (shadow.c, sections.c)",
            "loops": "candidate lists and band loops (loops.c, volume.c)",
            "volume": "candidate lists and band loops (loops.c, volume.c)",
            "hsr": "pass 1 (hsr.c)",
            "lex": "reading the scene (lex.c, scene.c)",
            "scene": "scene accessors (scene.c)",
            "fixed": "fixed point (fixed.c, fixed.h)",
            "view": "view and rays (view.c)",
        }.get(f, "firmware, other")
    if re.search(r"(?:^|[/ ])emu/", name) or "mach_" in name or "dsp_" in name:
        return "emulator (machine, display DMA)"
    if "libc.so" in name or "libc-" in name or re.search(r"\bmem(set|cpy|move)", name):
        return "libc (memset, memcpy, stdio)"
    return "other"


def profile_callgrind(cmd, workdir):
    """Instructions of one whole run by part: (total, [(part, count)])."""
    out = os.path.join(workdir, "callgrind.out")
    p = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=" + out] + cmd,
                       capture_output=True, text=True)
    if p.returncode != 0 or not os.path.exists(out):
        return None
    ann = subprocess.run(["callgrind_annotate", "--threshold=100", "--auto=no", "--inclusive=no", out],
                         capture_output=True, text=True).stdout
    os.remove(out)
    total, parts = 0, {}
    for line in ann.splitlines():
        m = re.match(r"\s*([\d,]+) \([^)]*\)\s+(.*)", line)
        if not m or "=>" in line:
            continue
        n, name = int(m.group(1).replace(",", "")), m.group(2)
        if "PROGRAM TOTALS" in name:
            total = n
            continue
        k = _part(name)
        parts[k] = parts.get(k, 0) + n
    return total, sorted(parts.items(), key=lambda kv: -kv[1])


def profile_perf(cmd, runs, workdir):
    """cpu-clock samples of `runs` whole runs by part: (samples, [(part, share)])."""
    data = os.path.join(workdir, "perf.data")
    script = " ; ".join(" ".join("'%s'" % c for c in cmd) + " >/dev/null 2>&1" for _ in range(runs))
    p = subprocess.run(["perf", "record", "-q", "-e", "cpu-clock", "-F", "20000", "-o", data,
                        "--", "sh", "-c", script], capture_output=True, text=True)
    if p.returncode != 0 or not os.path.exists(data):
        return None
    rep = subprocess.run(["perf", "report", "-i", data, "--no-children", "--sort", "dso,symbol",
                          "--stdio"], capture_output=True, text=True).stdout
    os.remove(data)
    parts, n = {}, 0
    sym_file = _symbol_files(cmd[0])
    for line in rep.splitlines():
        m = re.match(r"\s*([\d.]+)%\s+(\S+)\s+\[(.)\]\s+(\S+)", line)
        if not m:
            continue
        share, dso, kind, sym = float(m.group(1)), m.group(2), m.group(3), m.group(4)
        if dso in ("sh", "dash", "bash"):
            continue
        if kind == "k":
            name = "[kernel] " + sym
        elif dso.startswith("senko"):
            name = sym_file.get(sym, "") + " " + sym
        else:
            name = dso + " " + sym
        k = _part(name)
        parts[k] = parts.get(k, 0.0) + share
        n += 1
    tot = sum(parts.values()) or 1.0
    return n, sorted(((k, 100.0 * v / tot) for k, v in parts.items()), key=lambda kv: -kv[1])


def _symbol_files(binary):
    """symbol -> its source file, from the binary's debug line info."""
    files = {}
    p = subprocess.run(["nm", "-l", "--defined-only", binary], capture_output=True, text=True)
    for line in p.stdout.splitlines():
        parts = line.split()
        if len(parts) >= 4 and ":" in parts[3]:
            sym = parts[2].split(".")[0] if "." in parts[2] else parts[2]
            files[parts[2]] = parts[3].split(":")[0]
            files.setdefault(sym, parts[3].split(":")[0])
    return files


def tmpdir():
    return tempfile.mkdtemp(prefix="senko-bench-proc-")
