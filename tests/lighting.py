#!/usr/bin/env python3
"""lighting.py BUILD -- the lighting designer's tools against the
double-precision reference:

  grid       senko-emu --grid on every shipped scene (a work plane at 0.75 m
             and the floor, both shadings): the CSV is exactly the lux meter's
             --probe output at the same points; every value and the summary
             (stats grid_em, grid_emin, grid_emax, grid_u0, grid_points and
             the stderr line) within 1e-3 (exact; 1e-2 paper) + 1e-4 lux of
             senko-ref --grid; stdout carries nothing but the CSV; a picture
             asked for with -o is the one made without --grid; an 88,266-
             point grid runs in the core of an 11 x 10 one; bad specs exit 1
             with one line.
  falsecolor see falsecolor().

Prints a line per check and, last, "e2e_lighting: N passed, M failed".
"""
import json
import os
import re
import subprocess
import sys
import tempfile

BUILD = sys.argv[1] if len(sys.argv) > 1 else "build"
EMU = os.path.join(BUILD, "senko-emu")
REF = os.path.join(BUILD, "senko-ref")
TMP = tempfile.mkdtemp(prefix="senko-light-")
passed = failed = 0


def check(ok, what):
    global passed, failed
    if ok:
        passed += 1
    else:
        failed += 1
    print("%s %s" % ("ok  " if ok else "FAIL", what), flush=True)


def run(cmd):
    return subprocess.run(cmd, capture_output=True, text=True, timeout=900)


def floor_box(path):
    for line in open(path):
        m = re.match(r"\s*box\s+floor\s+min\s+(\S+)\s+(\S+)\s+(\S+)\s+max\s+(\S+)\s+(\S+)\s+(\S+)", line)
        if m:
            return [float(v) for v in m.groups()]
    return None


def mm(v):
    return round(v * 1000) / 1000


def csv_rows(text):
    lines = text.splitlines()
    if not lines or lines[0] != "x,y,z,lux":
        return None
    rows = []
    for l in lines[1:]:
        f = l.split(",")
        if len(f) != 4:
            return None
        rows.append(f)
    return rows


SUMMARY = re.compile(r"grid: (\d+) points \((\d+) x (\d+)\), Em (\S+) lx, Emin (\S+) lx, Emax (\S+) lx, U0 (\S+)")


def close(a, b, tol):
    return abs(a - b) <= tol * abs(b) + 1e-4


def grid_scene(scene, name):
    fb = floor_box(scene)
    if not fb:
        return
    x0, y0, _, x1, y1, ztop = fb
    # a margin of 0.2 m, about 15 x 15 points, at desk height and on the floor
    step = mm(max(x1 - x0, y1 - y0) / 14)
    for z in (0.75, mm(ztop + 0.001)):
        spec = "%g,%g,%g,%g,%g,%g" % (mm(x0 + 0.2), mm(y0 + 0.2), mm(x1 - 0.2), mm(y1 - 0.2), z, step)
        r = run([REF, scene, "--grid", spec])
        ref = csv_rows(r.stdout)
        rs = SUMMARY.search(r.stderr)
        if r.returncode != 0 or not ref or not rs:
            check(False, "%s grid %s: senko-ref failed: %s" % (name, spec, r.stderr.strip()[-200:]))
            continue
        for mode, tol in (("exact", 1e-3), ("paper", 1e-2)):
            what = "%s %s grid z=%g" % (name, mode, z)
            js = os.path.join(TMP, "g.json")
            e = run([EMU, scene, "--grid", spec, "--shading", mode, "--stats", js])
            rows = csv_rows(e.stdout)
            if e.returncode != 0 or rows is None:
                check(False, "%s: exit %d, stdout not the CSV: %s" % (what, e.returncode, e.stderr[-200:]))
                continue
            check(len(rows) == len(ref), "%s: %d points (senko-ref %d)" % (what, len(rows), len(ref)))
            # the same points, by the same text
            same_pts = all(a[:3] == b[:3] for a, b in zip(rows, ref))
            check(same_pts, "%s: the points are senko-ref's (y outer, x inner, whole mm)" % what)
            # the lux meter at those points, the same text
            pf = os.path.join(TMP, "p.txt")
            with open(pf, "w") as fh:
                for x, y, zz, _ in rows:
                    fh.write("%s %s %s 0 0 1\n" % (x, y, zz))
            p = run([EMU, scene, "--probe", pf, "--shading", mode])
            vals = p.stdout.split()
            check(p.returncode == 0 and vals == [r_[3] for r_ in rows],
                  "%s: every value identical to --probe at the same point" % what)
            bad = [(a, b) for a, b in zip(rows, ref) if not close(float(a[3]), float(b[3]), tol)]
            worst = max((abs(float(a[3]) - float(b[3])) / max(float(b[3]), 1e-9)
                         for a, b in zip(rows, ref) if float(b[3]) > 1e-3), default=0)
            check(not bad, "%s: %d values, worst relative error %.2e, %d beyond %g%s" % (
                what, len(rows), worst, len(bad), tol, (": %s vs %s" % bad[0]) if bad else ""))
            st = json.load(open(js))
            es = SUMMARY.search(e.stderr)
            ref_sum = [float(rs.group(k)) for k in (4, 5, 6, 7)]
            fw_sum = [st["grid_em"], st["grid_emin"], st["grid_emax"], st["grid_u0"]]
            ok = st["grid_points"] == int(rs.group(1)) and all(close(a, b, tol) for a, b in zip(fw_sum, ref_sum))
            check(ok, "%s: Em %.6g Emin %.6g Emax %.6g U0 %.6g (senko-ref %.6g %.6g %.6g %.6g)" % (
                (what,) + tuple(fw_sum) + tuple(ref_sum)))
            ok = es is not None and int(es.group(1)) == st["grid_points"] and all(
                close(float(es.group(k)), v, 1e-6) for k, v in zip((4, 5, 6, 7), fw_sum))
            check(ok, "%s: the stderr summary says what --stats does" % what)


def grid_cli():
    s = "scenes/fig7a.scn"
    # a picture asked for: the same picture as without the grid; the CSV still on stdout
    a, b = os.path.join(TMP, "a.ppm"), os.path.join(TMP, "b.ppm")
    e1 = run([EMU, s, "--grid", "0,0,1,1,0.75,0.5", "-o", a])
    e2 = run([EMU, s, "-o", b])
    check(e1.returncode == 0 and e2.returncode == 0 and open(a, "rb").read() == open(b, "rb").read(),
          "--grid with -o: the picture is the one without --grid")
    rows = csv_rows(e1.stdout)
    check(rows is not None and len(rows) == 9, "--grid with -o: the CSV still on stdout (%s rows)" % (
        len(rows) if rows is not None else None))
    # a big grid: 313 x 282 points, in the core one point takes
    js1, js2 = os.path.join(TMP, "1.json"), os.path.join(TMP, "2.json")
    big = run([EMU, s, "--grid", "-2.5,-1.5,2.5,3,0.75,0.016", "--stats", js1])
    one = run([EMU, s, "--grid", "-2.5,-1.5,2.5,3,0.75,0.5", "--stats", js2])
    nb = len(big.stdout.splitlines()) - 1
    st1, st2 = (json.load(open(js1)), json.load(open(js2))) if big.returncode == 0 and one.returncode == 0 else ({}, {})
    check(big.returncode == 0 and nb == st1.get("grid_points") == 313 * 282,
          "a %d-point grid runs (exit %d)" % (nb, big.returncode))
    check(st1.get("heap_words_peak") is not None and st1.get("core_words_peak") == st2.get("core_words_peak") and
          st1.get("heap_words_peak") == st2.get("heap_words_peak"),
          "the big grid takes the core of an 11 x 10 one: %s vs %s words (data %s vs %s)" % (
              st1.get("core_words_peak"), st2.get("core_words_peak"), st1.get("heap_words_peak"),
              st2.get("heap_words_peak")))
    for args, what in (
            (["--grid", "1,0,0,1,0.75,0.5"], "X1 is less than X0"),
            (["--grid", "0,1,1,0,0.75,0.5"], "Y1 is less than Y0"),
            (["--grid", "0,0,1,1,0.75,0"], "STEP must be above 0"),
            (["--grid", "0,0,1,1,0.75,-0.5"], "STEP must be above 0"),
            (["--grid", "-10,-10,10,10,0.75,0.05"], "401 x 401 = 160801 points; at most 100000"),
            (["--grid", "0,0,1,1,0.75,0.0005"], "is not a whole millimetre"),
            (["--grid", "0,0,40,1,0.75,0.5"], "beyond +-32.767 m"),
            (["--grid", "0,0,1,1,0.75"], "expected X0,Y0,X1,Y1,Z,STEP"),
            (["--grid", "0,0,1,1,0.75,0.5,1"], "expected X0,Y0,X1,Y1,Z,STEP"),
            (["--grid", "a,0,1,1,0.75,0.5"], "expected X0,Y0,X1,Y1,Z,STEP"),
            (["--grid", "0,0,1,1,0.75,0.5", "--probe", "/dev/null"], "one lux-meter run at a time"),
    ):
        r = run([EMU, s] + args)
        lines = r.stderr.splitlines()
        check(r.returncode == 1 and r.stdout == "" and len(lines) == 1 and what in lines[0],
              "%s: exit %d, one line: %s" % (" ".join(args), r.returncode, r.stderr.strip()))


def main():
    for tool in (EMU, REF):
        if not os.access(tool, os.X_OK):
            print("lighting: %s missing" % tool)
            print("e2e_lighting: 0 passed, 1 failed")
            sys.exit(1)
    for f in sorted(os.listdir("scenes")):
        if f.endswith(".scn"):
            grid_scene(os.path.join("scenes", f), f[:-4])
    grid_cli()
    print("e2e_lighting: %d passed, %d failed" % (passed, failed))
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
