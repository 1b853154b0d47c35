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
  falsecolor senko-emu --view falsecolor against senko-ref --view falsecolor
             (the same ramp and line rule in double, no legend) and its
             --lux-map (each pixel's face and E): outside the legend's box
             (columns 0-63, rows 0-227) every pixel is the reference's, but
             for the edge mask, +-1 of the ramp's rounding, and isolux
             pixels where E lies within 1e-3 S of the line's level, and at
             most 0.5% of pixels whose colour is that of an E within 1%
             (3% paper: the lux meter's tolerance off its 2^-16 m grid);
             every black line pixel of the firmware sits where the
             reference's E crosses a level (to 1e-3 S) between it and its
             left or upper neighbour on the same face (or that neighbour is
             on the edge mask), and every such crossing clear of the levels
             by 1e-3 S between pixels off the mask is drawn; the box holds
             the legend (the scene is not
             drawn there, and nothing of the legend outside it); the
             ramp's luminance rises with E along a floor whose E is known;
             tubes white, E above the scale at the top colour; the frame is
             the same over the link; bad options exit 1 with one line.
  docs       the room example of docs/lighting.md and README.md: the summary
             line and CSV head the documents show are what the commands
             print (they drifted once, after issue 14).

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


# ---- false colour -------------------------------------------------------------

LEG_W, LEG_H = 64, 228
RAMP_TOP = (242, 231, 2)


def ppm(path):
    return open(path, "rb").read()[-512 * 512 * 3:]


def luxmap(path):
    import struct
    d = open(path, "rb").read()
    d = d[d.index(b"\n") + 1:]
    face = [0] * (512 * 512)
    e = [0.0] * (512 * 512)
    for k in range(512 * 512):
        face[k], e[k] = struct.unpack_from("<id", d, 12 * k)
    return face, e


def luminance(c):
    def lin(v):
        v /= 255
        return v / 12.92 if v <= 0.04045 else ((v + 0.055) / 1.055) ** 2.4
    return 0.2126 * lin(c[0]) + 0.7152 * lin(c[1]) + 0.0722 * lin(c[2])


RAMP = [(28, 32, 105), (20, 37, 109), (9, 41, 112), (0, 45, 113), (1, 50, 112), (0, 53, 112),
    (1, 57, 112), (0, 60, 112), (1, 64, 113), (2, 67, 114), (0, 70, 115), (2, 74, 116),
    (0, 77, 118), (2, 80, 119), (1, 83, 121), (2, 87, 122), (3, 90, 124), (1, 93, 126),
    (2, 97, 127), (1, 100, 129), (3, 103, 130), (1, 106, 132), (3, 110, 134), (1, 113, 135),
    (3, 116, 137), (1, 120, 138), (3, 123, 140), (5, 127, 141), (2, 130, 142), (3, 134, 143),
    (5, 137, 144), (1, 141, 145), (3, 144, 146), (1, 148, 147), (4, 151, 147), (3, 155, 147),
    (3, 158, 147), (4, 162, 146), (17, 166, 145), (26, 169, 144), (34, 172, 143), (41, 176, 141),
    (48, 179, 139), (55, 183, 137), (62, 186, 134), (70, 190, 131), (77, 193, 128), (84, 196, 124),
    (92, 199, 120), (100, 202, 115), (108, 205, 110), (116, 208, 105), (125, 211, 99), (133, 214, 92),
    (142, 217, 85), (152, 219, 77), (162, 222, 68), (172, 224, 59), (182, 226, 47), (193, 228, 32),
    (205, 229, 3), (217, 230, 2), (230, 231, 1), (242, 231, 2)]  # falsecolor.h (docs/lighting.md)


def ramp(t):
    return RAMP[0 if t <= 0 else 63 if t >= 1 else min(int(64 * t), 63)]


def ramp_near(px, t, rtol):
    """px is within 1 of the ramp's colour at some t' within rtol of t"""
    for q in range(-20, 21):
        c = ramp(t * (1 + rtol * q / 20))
        if max(abs(px[i] - c[i]) for i in range(3)) <= 1:
            return True
    return False


def fc_scene(scene, name, scale=None, n=8, mode="exact"):
    what = "%s falsecolor %s scale %s contours %d" % (name, mode, scale, n)
    fw, rf, mk, lx = (os.path.join(TMP, name + x) for x in ("-fc.ppm", "-fcref.ppm", "-fc.pgm", "-fc.lux"))
    extra = (["--scale", str(scale)] if scale else []) + ["--contours", str(n)]
    e = run([EMU, scene, "--view", "falsecolor", "-o", fw, "--shading", mode] + extra)
    r = run([REF, scene, "--view", "falsecolor", "-o", rf, "--edge-mask", mk, "--lux-map", lx] + extra)
    if e.returncode != 0 or r.returncode != 0:
        check(False, "%s: senko-emu exit %d, senko-ref exit %d: %s %s" % (
            what, e.returncode, r.returncode, e.stderr[-200:], r.stderr[-200:]))
        return
    a, b, m = ppm(fw), ppm(rf), open(mk, "rb").read()[-512 * 512:]
    face, E = luxmap(lx)
    if scale is None:
        scale = float(re.search(r"^exposure\s+(\S+)", open(scene).read(), re.M).group(1))
    tol = 1e-3 * scale if mode == "exact" else 1e-2 * scale
    rtol = 1e-2 if mode == "exact" else 3e-2  # the lux meter's 1e-3 needs its 2^-16 m grid: pixels are not on it
    levels = [k * scale / n for k in range(1, n + 1)]

    def crosses(p, q, margin):
        """E crosses a level between pixels p and q: by at least margin on
        each side (margin > 0), or within -margin of one (margin < 0)"""
        lo, hi = min(E[p], E[q]), max(E[p], E[q])
        return any(lo < L - margin and hi >= L + margin for L in levels)

    same = unexplained = lines = drawn = missed = stray = near = 0
    first = miss1 = None
    for k in range(512 * 512):
        i, j = k % 512, k // 512
        if i < LEG_W and j < LEG_H:
            continue
        pa, pb = a[3 * k:3 * k + 3], b[3 * k:3 * k + 3]
        on_face = face[k] >= 0 and not m[k]
        nball = [q for q in ((k - 1) if i > 0 else -1, (k - 512) if j > 0 else -1) if q >= 0 and face[q] == face[k]]
        nb = [q for q in nball if not m[q]]  # neighbours off the edge mask
        if on_face and pa == b"\0\0\0":
            lines += 1
            if not any(crosses(k, q, -tol) or m[q] for q in nball):
                stray += 1
        if on_face and n and any(crosses(k, q, tol) for q in nb):
            drawn += 1
            if pa != b"\0\0\0":
                missed += 1
                if miss1 is None:
                    miss1 = (i, j, E[k], [E[q] for q in nb], tuple(pa), tuple(pb))
        if pa == pb:
            same += 1
            continue
        if m[k] or max(abs(pa[c] - pb[c]) for c in range(3)) <= 1:
            continue
        if on_face and ramp_near(pa, E[k] / scale, rtol):
            near += 1  # E within the lux meter's tolerance of the reference's
            continue
        if on_face and (pa == b"\0\0\0" or pb == b"\0\0\0") and any(crosses(k, q, -tol) or m[q] for q in nball):
            continue
        unexplained += 1
        if first is None:
            first = (i, j, tuple(pa), tuple(pb), E[k])
    out = 512 * 512 - LEG_W * LEG_H
    check(unexplained == 0 and same >= 0.99 * out and near <= 0.005 * out,
          "%s: outside the legend %.3f%% identical, %d within %g of E, %d unexplained%s" % (
              what, 100.0 * same / out, near, rtol, unexplained, (" e.g. %s" % (first,)) if first else ""))
    if n:
        check(lines > 100 and stray == 0, "%s: %d line pixels, %d where the reference's E crosses no level" % (
            what, lines, stray))
        check(drawn > 100 and missed == 0, "%s: %d clear crossings, %d not drawn%s" % (
            what, drawn, missed, (" e.g. %s" % (miss1,)) if miss1 else ""))
    # the box: the legend (its grey, the bar), and the scene only outside it
    grey = sum(1 for j in range(LEG_H) for i in range(LEG_W) if a[3 * (j * 512 + i):3 * (j * 512 + i) + 3] == b"\x20\x20\x20")
    top = a[3 * (20 * 512 + 10):3 * (20 * 512 + 10) + 3]
    check(grey > 0.5 * LEG_W * LEG_H and tuple(top) == (241, 231, 3) or tuple(top)[0] > 230,
          "%s: the box holds the legend (%d grey pixels, bar top %s)" % (what, grey, tuple(top)))


def falsecolor():
    # every shipped scene, default scale; a few with scale and line counts
    for f in sorted(os.listdir("scenes")):
        if f.endswith(".scn"):
            fc_scene(os.path.join("scenes", f), f[:-4])
    fc_scene("scenes/fig7d.scn", "fig7d", scale=60, n=5)
    fc_scene("scenes/fig7a.scn", "fig7a", scale=100, n=20, mode="paper")
    fc_scene("scenes/office30.scn", "office30", scale=35.5, n=0)
    # the ramp along a floor whose E falls off from under a lamp: luminance
    # rises with E; at the scale and above the top colour; tubes white
    sc = os.path.join(TMP, "floor.scn")
    with open(sc, "w") as fh:
        fh.write("senko 1\ncamera eye 0 -4 3 look 0 0 0 fov 60\nexposure 60\n"
                 "lamp tube from -0.6 0 1.5 to 0.6 0 1.5 intensity 253\n"
                 "box floor min -6 -6 -0.05 max 6 6 0 color 0.5 0.5 0.5\nend\n")
    fw, lx = os.path.join(TMP, "floor.ppm"), os.path.join(TMP, "floor.lux")
    e = run([EMU, sc, "--view", "falsecolor", "--contours", "0", "-o", fw])
    e8 = run([EMU, sc, "--view", "falsecolor", "-o", os.path.join(TMP, "floor8.ppm")])
    r = run([REF, sc, "--lux-map", lx])
    if e.returncode or r.returncode:
        check(False, "floor: exit %d/%d" % (e.returncode, r.returncode))
        return
    a = ppm(fw)
    face, E = luxmap(lx)
    pts = sorted((E[k], luminance(a[3 * k:3 * k + 3]), k) for k in range(256 * 512 + 64, 256 * 512 + 512) if face[k] >= 0)
    rises = all(pts[q + 1][1] >= pts[q][1] - 1e-12 for q in range(len(pts) - 1))
    check(len(pts) > 300 and rises and pts[-1][0] > 2 * pts[0][0],
          "floor: along row 256, %d pixels, E %.4g .. %.4g lux: the ramp's luminance never falls" % (
              len(pts), pts[0][0], pts[-1][0]) if pts else "floor: no floor pixels")
    over = [k for k in range(512 * 512) if face[k] >= 0 and E[k] > 60.5 and (k % 512 >= LEG_W or k // 512 >= LEG_H)]
    check(over and all(tuple(a[3 * k:3 * k + 3]) == RAMP_TOP for k in over),
          "floor: the %d pixels above the scale take the ramp's top colour" % len(over))
    tube = [k for k in range(512 * 512) if face[k] <= -2]
    check(tube and all(a[3 * k:3 * k + 3] == b"\xff\xff\xff" for k in tube),
          "floor: the %d tube pixels are white" % len(tube))
    # over the link: the same frame
    host = os.path.join(BUILD, "senko-host")
    lk = os.path.join(TMP, "link.ppm")
    h = run([host, "-q", "-o", lk, "--", EMU, sc, "--view", "falsecolor", "--link", "stdio"])
    check(h.returncode == 0 and e8.returncode == 0 and os.path.exists(lk) and
          ppm(lk) == ppm(os.path.join(TMP, "floor8.ppm")),
          "the false-colour frame over the link is the one -o writes (senko-host exit %d)" % h.returncode)
    # grid and picture in one run
    g = run([EMU, sc, "--grid", "-1,-1,1,1,0,0.5", "--view", "falsecolor", "-o", os.path.join(TMP, "g.ppm")])
    rows = csv_rows(g.stdout)
    check(g.returncode == 0 and rows is not None and len(rows) == 25 and ppm(os.path.join(TMP, "g.ppm")) ==
          ppm(os.path.join(TMP, "floor8.ppm")),
          "--grid with --view falsecolor: the CSV and the picture in one run")
    for args, what in (
            (["--view", "falsecolor", "--scale", "0"], "--scale 0: must be a number of lux above 0"),
            (["--view", "falsecolor", "--scale", "-5"], "above 0 and below 32768"),
            (["--view", "falsecolor", "--scale", "40000"], "above 0 and below 32768"),
            (["--view", "falsecolor", "--scale", "lots"], "above 0 and below 32768"),
            (["--view", "falsecolor", "--contours", "21"], "--contours 21: must be a whole number 0 to 20"),
            (["--view", "falsecolor", "--contours", "-1"], "must be a whole number 0 to 20"),
            (["--view", "falsecolor", "--contours", "2.5"], "must be a whole number 0 to 20"),
            (["--scale", "100"], "--scale: only with --view falsecolor"),
            (["--view", "normal", "--contours", "4"], "--contours: only with --view falsecolor"),
            (["--view", "sepia"], "--view sepia: must be normal or falsecolor"),
            (["--view", "falsecolor", "--probe", "/dev/null"], "--probe makes none"),
    ):
        r = run([EMU, sc] + args)
        lines = r.stderr.splitlines()
        check(r.returncode == 1 and r.stdout == "" and len(lines) == 1 and what in lines[0],
              "%s: exit %d, one line: %s" % (" ".join(args), r.returncode, r.stderr.strip()))


def docs_example():
    """The room example of docs/lighting.md (and README.md's summary line):
    the lines the documents show are the ones the commands print."""
    obj2scn = os.path.join(BUILD, "senko-obj2scn")
    scn, png = os.path.join(TMP, "room.scn"), os.path.join(TMP, "room-fc.png")
    r = run([obj2scn, "scenes/room.obj", "-o", scn])
    check(r.returncode == 0, "docs example: senko-obj2scn scenes/room.obj (exit %d)" % r.returncode)
    r = run([EMU, scn, "--grid", "0.6,0.5,3.8,3.1,0.75,0.2", "--view", "falsecolor",
             "--scale", "150", "-o", png])
    summary = r.stderr.strip().splitlines()[-1] if r.stderr.strip() else ""
    head = r.stdout.splitlines()[:3]
    check(r.returncode == 0 and summary.startswith("grid: "),
          "docs example: senko-emu room.scn --grid ... (exit %d)" % r.returncode)
    doc = open("docs/lighting.md").read()
    m = re.search(r"^    \$ senko-emu room\.scn --grid .*\n    (grid: .*)\n    \$ head -3 room\.csv\n"
                  r"((?:    .*\n){3})", doc, re.M)
    check(m is not None, "docs/lighting.md shows the room example's summary and CSV head")
    if m:
        check(m.group(1) == summary, "docs/lighting.md's summary line is what senko-emu prints "
              "(doc: %s; printed: %s)" % (m.group(1), summary))
        shown = [l[4:] for l in m.group(2).splitlines()]
        check(shown == head, "docs/lighting.md's CSV head is what senko-emu prints "
              "(doc: %s; printed: %s)" % (shown, head))
    readme = open("README.md").read()
    check(("    " + summary + "\n") in readme,
          "README.md's room summary line is what senko-emu prints (%s)" % summary)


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
    falsecolor()
    docs_example()
    print("e2e_lighting: %d passed, %d failed" % (passed, failed))
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
