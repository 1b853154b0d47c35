#!/usr/bin/env python3
"""accuracy.py BUILD [--seeds N] [--json FILE] -- the firmware against the
double-precision reference, on every shipped scene, on one scene per hard
case of the shadow method (tools/mkscenes.py hard) and on random ones.

Per scene, both shading modes:
  picture  build/senko-emu -o vs build/senko-ref -o; senko-cmp with the
           reference's edge mask (pixels whose centre lies within 0.02 px
           of a change of the visible face: there a silhouette crosses the
           pixel centre and either answer is right) and with a one-pixel
           band around silhouettes (--edge-px 1).  Exact mode must have
           >= 99.99% of all pixels within 1 level and no pixel outside the
           mask (hence none outside the band) more than 8 levels off; paper
           mode has the share widened by its documented approximation
           (LIMITS below).
  probes   lux-meter readings at points on the floor (1 mm above it, normal
           up: many in penumbra near the solids) and at random points and
           normals in the room, on the lux meter's 2^-16 m grid; |E_fw - E_ref| <= tol * E_ref + 1e-4 lux
           with tol 0.1% (exact) and 1% (paper); and at points on the
           floor's face itself (z of its top exactly), tol 1e-4 (exact),
           whether the whole lamp is seen or some of it is hidden; and at
           points of the floor's face deep in penumbra, near the umbra's
           edge (found by bisection on senko-ref's readings: 0.2% to 2% of
           the unshadowed light), tol 1e-4 plus 1e-6 lux.
The near-plane family (tools/mkscenes.py near: lamps 10 mm .. 20 um from a
wall, parallel, leaning, one end near) comes with probe files of points on
the wall's face from 20 um to 1 m off the lamp: exact mode within 1e-4
(also where the block shadows them).
Prints a line per check and, last, "e2e_accuracy: N passed, M failed".
"""
import json
import os
import random
import re
import subprocess
import sys
import tempfile
import zlib

BUILD = sys.argv[1] if len(sys.argv) > 1 and not sys.argv[1].startswith("-") else "build"
SEEDS = 6
JSON_OUT = None
args = sys.argv[2:] if len(sys.argv) > 1 and not sys.argv[1].startswith("-") else sys.argv[1:]
i = 0
while i < len(args):
    if args[i] == "--seeds":
        SEEDS = int(args[i + 1]); i += 2
    elif args[i] == "--json":
        JSON_OUT = args[i + 1]; i += 2
    else:
        sys.exit("usage: accuracy.py BUILD [--seeds N] [--json FILE]")

EMU = os.path.join(BUILD, "senko-emu")
REF = os.path.join(BUILD, "senko-ref")
CMP = os.path.join(BUILD, "senko-cmp")
TMP = tempfile.mkdtemp(prefix="senko-acc-")
# mode: (share within 1 level, pixels > 8 off outside the mask, probe tolerance)
LIMITS = {"exact": (0.9999, 0, 1e-3), "paper": (0.99, 0, 1e-2)}
FACE_TOL = 1e-4  # exact mode, points on faces (and the near-plane family), in penumbra too: the
                 # visible parts' ends are held to 2^-24 m (60 nm of lamp; penumbra points had
                 # 1e-3 while they were Q16.16, docs/algorithm.md)
DEEP_FLOOR = 1e-6  # lux: the absolute part of the deep-penumbra probes' tolerance (readings
                   # there are 0.05 lux and up; the lux meter prints 7 digits)
DEEP_CLEAR = 0.001  # metres: deep probes keep this far from every object (the firmware's
                    # contact rule takes P within 0.24 mm of one as on it, penumbra.h PEN_EPS)

passed = failed = 0
results = []


def check(ok, what):
    global passed, failed
    if ok:
        passed += 1
    else:
        failed += 1
    print("%s %s" % ("ok  " if ok else "FAIL", what), flush=True)


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, timeout=600, **kw)


def floor_box(path):
    for line in open(path):
        m = re.match(r"\s*box\s+floor\s+min\s+(\S+)\s+(\S+)\s+(\S+)\s+max\s+(\S+)\s+(\S+)\s+(\S+)", line)
        if m:
            return [float(v) for v in m.groups()]
    return [-2, -1, -0.05, 2, 3, 0]


def object_boxes(path):
    """The bounding boxes of the scene's objects but the floor (box statements,
    polyhedra's v lines), in metres."""
    boxes, cur = [], None
    for line in open(path):
        w = line.split("#")[0].split()
        if not w:
            continue
        if w[0] == "box" and len(w) >= 10 and w[1] != "floor":
            v = [float(x) for x in w[3:6] + w[7:10]]
            boxes.append(v)
        elif w[0] == "polyhedron":
            cur = []
            boxes.append(cur)
        elif w[0] == "v" and cur is not None:
            x, y, z = (float(t) for t in w[1:4])
            if not cur:
                cur.extend([x, y, z, x, y, z])
            for k, t in enumerate((x, y, z)):
                cur[k] = min(cur[k], t)
                cur[3 + k] = max(cur[3 + k], t)
        elif w[0] not in ("v", "f"):
            cur = None
    return [b for b in boxes if b]


def probes(path, seed):
    """Points 1 mm above the floor on a grid, and random points in the room."""
    x0, y0, _, x1, y1, z1 = floor_box(path)
    rnd = random.Random(seed)
    pts = []
    n = 12
    for a in range(n):
        for b in range(n):
            x = x0 + (x1 - x0) * (a + 0.5) / n
            y = y0 + (y1 - y0) * (b + 0.5) / n
            pts.append((x, y, z1 + 0.001, 0, 0, 1))
    for _ in range(40):
        nx, ny, nz = rnd.gauss(0, 1), rnd.gauss(0, 1), rnd.gauss(0, 1)
        pts.append((rnd.uniform(x0, x1), rnd.uniform(y0, y1), rnd.uniform(0.05, 2.0), nx, ny, nz))
    # The lux meter holds positions to 2^-16 m (15 um, docs/machine.md);
    # the points are written on that grid (exactly, as finite decimals) so
    # both renderers measure at the same place.  Deep in a penumbra the
    # reading changes by ~1% per 10 um: the grid matters there.
    q = lambda v: round(v * 65536) / 65536
    f = os.path.join(TMP, "probe.txt")
    with open(f, "w") as fh:
        for p in pts:
            fh.write("%.16f %.16f %.16f %.6f %.6f %.6f\n" % (q(p[0]), q(p[1]), q(p[2]), p[3], p[4], p[5]))
    # on the floor's top face exactly (z1 is whole mm: its Q16.16 rounding
    # is the point the lux meter holds, within 7.6 um; the points are
    # written at that same value so both renderers measure there)
    g = os.path.join(TMP, "probe-face.txt")
    with open(g, "w") as fh:
        for a in range(9):
            for b in range(9):
                x = x0 + (x1 - x0) * (a + 0.37) / 9
                y = y0 + (y1 - y0) * (b + 0.61) / 9
                fh.write("%.16f %.16f %.16f 0 0 1\n" % (q(x), q(y), q(z1)))
    return f, g


def probe_check(scene, name, mode, pf, ref_e, tol, what, pens=None, floor=1e-4):
    """The lux meter against senko-ref's readings ref_e: within tol relative
    plus floor lux; the points pens marks as in penumbra reported apart."""
    p = run([EMU, scene, "--probe", pf, "--shading", mode])
    fw_e = [float(v) for v in p.stdout.split()] if p.returncode == 0 else []
    if len(fw_e) != len(ref_e) or not ref_e:
        check(False, "%s %s %s: %d values from senko-emu (exit %d), %d from senko-ref: %s" % (
            name, mode, what, len(fw_e), p.returncode, len(ref_e), p.stderr.strip()[-200:]))
        return None
    worst, worst_i = 0.0, 0
    bad = 0
    for k, (a, b) in enumerate(zip(fw_e, ref_e)):
        pen = bool(pens and pens[k])
        err = abs(a - b) / max(b, 1e-9)
        if abs(a - b) > tol * b + floor:
            bad += 1
        if b > 1e-3 and err > worst and not pen:
            worst, worst_i = err, k
    extra = ""
    if pens:
        pw = max([abs(a - b) / b for a, b, q in zip(fw_e, ref_e, pens) if q and b > 1e-3] or [0])
        extra = "; %d in penumbra, worst %.2e" % (sum(pens), pw)
    check(bad == 0, "%s %s %s: %d points, worst relative error %.2e (point %d: %.6g vs %.6g), %d beyond %.2g%%%s" % (
        name, mode, what, len(ref_e), worst, worst_i, fw_e[worst_i], ref_e[worst_i], bad, 100 * tol, extra))
    return worst, bad


def ref_probe(scene, pf, *extra):
    rp = run([REF, scene, "--probe", pf] + list(extra))
    return [float(v) for v in rp.stdout.split()]


def deep_probes(scene, name):
    """Points of the floor's top face deep in penumbra: between neighbours
    of a 48 x 48 grid on it where senko-ref's share of the unshadowed light
    goes from below to above a target (0.5% or 2%), bisected (14 steps, on
    the lux meter's 2^-16 m grid) to the point where it crosses it.  Keeps
    those that read at least 0.05 lux, see 0.1% to 5% of the light, lie
    DEEP_CLEAR or more from every object's bounding box.
    Returns the probe file, or None when the floor has no such edge."""
    x0, y0, _, x1, y1, z1 = floor_box(scene)
    q = lambda v: round(v * 65536) / 65536
    n = 48
    boxes = object_boxes(scene)

    def clear(p, d=DEEP_CLEAR):
        for b in boxes:
            dx = max(b[0] - p[0], p[0] - b[3], 0)
            dy = max(b[1] - p[1], p[1] - b[4], 0)
            dz = max(b[2] - z1, z1 - b[5], 0)
            if dx * dx + dy * dy + dz * dz < d * d:
                return False
        return True
    f = os.path.join(TMP, "probe-deep.txt")

    def share(pts):
        with open(f, "w") as fh:
            for x, y in pts:
                fh.write("%.16f %.16f %.16f 0 0 1\n" % (q(x), q(y), q(z1)))
        e, free = ref_probe(scene, f), ref_probe(scene, f, "--no-shadows")
        if len(e) != len(pts) or len(free) != len(pts):
            return None
        return [(a, a / b if b > 0 else 1.0) for a, b in zip(e, free)]

    grid = [(x0 + (x1 - x0) * (a + 0.5) / n, y0 + (y1 - y0) * (b + 0.5) / n)
            for a in range(n) for b in range(n)]
    g = share(grid)
    if g is None:
        return None
    segs = []
    for a in range(n):
        for b in range(n):
            for da, db in ((1, 0), (0, 1)):
                if a + da < n and b + db < n:
                    i, j = a * n + b, (a + da) * n + b + db
                    t = 0.005 if (a + b) % 2 else 0.02
                    lo, hi = (i, j) if g[i][1] < g[j][1] else (j, i)
                    if g[lo][1] < t < g[hi][1]:
                        segs.append([grid[lo], grid[hi], t])
    rnd = random.Random(zlib.crc32(name.encode()))
    rnd.shuffle(segs)
    segs = segs[:32]
    if not segs:
        return None
    for _ in range(14):
        mid = [((s[0][0] + s[1][0]) / 2, (s[0][1] + s[1][1]) / 2) for s in segs]
        m = share(mid)
        if m is None:
            return None
        for s, p, (e, r) in zip(segs, mid, m):
            if r < s[2]:
                s[0] = p
            else:
                s[1] = p
    fin = [s[1] for s in segs]
    m = share(fin)
    if m is None:
        return None
    keep = [p for p, (e, r) in zip(fin, m) if e >= 0.05 and 0.001 <= r <= 0.05 and clear(p)]
    if not keep:
        return None
    with open(f, "w") as fh:
        for x, y in keep:
            fh.write("%.16f %.16f %.16f 0 0 1\n" % (q(x), q(y), q(z1)))
    return f


def face_pens(scene, pf, ref_e):
    """Which points are in penumbra: the reference's reading is not its
    unshadowed one (some of a lamp is hidden)."""
    free = ref_probe(scene, pf, "--no-shadows")
    if len(free) != len(ref_e):
        return None
    return [abs(a - b) > 1e-9 * b for a, b in zip(ref_e, free)]


def one(scene, name, extra_probes=None):
    ref_png = os.path.join(TMP, name + "-ref.png")
    mask = os.path.join(TMP, name + "-mask.pgm")
    band = os.path.join(TMP, name + "-band.pgm")
    r = run([REF, scene, "-o", ref_png, "--edge-mask", mask])
    if r.returncode != 0:
        check(False, "%s: senko-ref failed: %s" % (name, r.stderr.strip()[-200:]))
        return
    r = run([REF, scene, "--edge-mask", band, "--edge-px", "1"])
    if r.returncode != 0:
        check(False, "%s: senko-ref --edge-px 1 failed: %s" % (name, r.stderr.strip()[-200:]))
        return
    pf, pface = probes(scene, zlib.crc32(name.encode()))
    ref_e = ref_probe(scene, pf)
    ref_face = ref_probe(scene, pface)
    pen_face = face_pens(scene, pface, ref_face)
    ref_extra = ref_probe(scene, extra_probes) if extra_probes else None
    pen_extra = face_pens(scene, extra_probes, ref_extra) if extra_probes else None
    pdeep = deep_probes(scene, name)
    ref_deep = ref_probe(scene, pdeep) if pdeep else None
    for mode in ("exact", "paper"):
        share, maxoff, tol = LIMITS[mode]
        png = os.path.join(TMP, "%s-%s.png" % (name, mode))
        r = run([EMU, scene, "-o", png, "--shading", mode])
        if r.returncode != 0:
            check(False, "%s %s: senko-emu failed (%d): %s" % (name, mode, r.returncode, r.stderr.strip()[-200:]))
            continue
        c = run([CMP, png, ref_png, "--mask", mask, "--json", "-"])
        cb = run([CMP, png, ref_png, "--mask", band, "--json", "-"])
        try:
            js = json.loads(c.stdout)
            jb = json.loads(cb.stdout)
        except ValueError:
            check(False, "%s %s: senko-cmp: %s" % (name, mode, c.stderr.strip() + cb.stderr.strip()))
            continue
        ok = js["within1"] >= share and js["off8_outside_mask"] <= maxoff and jb["off8_outside_mask"] <= maxoff
        check(ok, "%s %s picture: %.4f%% within 1 level, %d px > 8 off outside the edge mask (%d masked), "
              "worst %d; outside the 1-px silhouette band %d px > 8 off (%d in it), worst %d" % (
                  name, mode, 100 * js["within1"], js["off8_outside_mask"], js["masked_pixels"],
                  js["worst_outside_mask"], jb["off8_outside_mask"], jb["off8_inside_mask"],
                  jb["worst_outside_mask"]))
        pr = probe_check(scene, name, mode, pf, ref_e, tol, "probes")
        if pr is None:
            continue
        worst, bad = pr
        entry = {"scene": name, "mode": mode, "within1": js["within1"],
                 "off8_outside_mask": js["off8_outside_mask"], "worst_level": js["worst_outside_mask"],
                 "masked": js["masked_pixels"], "off8_outside_band": jb["off8_outside_mask"],
                 "off8_in_band": jb["off8_inside_mask"], "probe_worst_rel": worst, "probe_bad": bad,
                 "probes": len(ref_e)}
        if mode == "exact":
            fr = probe_check(scene, name, mode, pface, ref_face, FACE_TOL, "probes on the floor's face",
                             pen_face)
            if fr:
                entry["face_probe_worst_rel"] = fr[0]
            if ref_deep:
                dr = probe_check(scene, name, mode, pdeep, ref_deep, FACE_TOL,
                                 "probes deep in penumbra on the floor's face", floor=DEEP_FLOOR)
                if dr:
                    entry["deep_probe_worst_rel"] = dr[0]
            if ref_extra is not None:
                xr = probe_check(scene, name, mode, extra_probes, ref_extra, FACE_TOL,
                                 "probes on the wall near the lamp", pen_extra)
                if xr:
                    entry["near_probe_worst_rel"] = xr[0]
        results.append(entry)


def main():
    for tool in (EMU, REF, CMP):
        if not os.access(tool, os.X_OK):
            print("accuracy: %s missing" % tool)
            print("e2e_accuracy: 0 passed, 1 failed")
            sys.exit(1)
    for f in sorted(os.listdir("scenes")):
        if f.endswith(".scn"):
            one(os.path.join("scenes", f), f[:-4])
    hard = os.path.join(TMP, "hard")
    subprocess.run([sys.executable, "tools/mkscenes.py", "hard", hard], check=True)
    for f in sorted(os.listdir(hard)):
        one(os.path.join(hard, f), f[:-4])
    for seed in range(1, SEEDS + 1):
        sc = os.path.join(TMP, "random%d.scn" % seed)
        subprocess.run([sys.executable, "tools/mkscenes.py", "random", str(seed), sc], check=True)
        one(sc, "random%d" % seed)
    # silhouettes: the 36-box grids of two lamps where, before the camera
    # was read on the firmware's grid, 5 pixels showed another object
    for kind in ("grid", "dense"):
        sc = os.path.join(TMP, "%s36.scn" % kind)
        subprocess.run([sys.executable, "tools/mkscenes.py", kind, "36", sc], check=True)
        one(sc, "%s36" % kind)
    near = os.path.join(TMP, "near")
    subprocess.run([sys.executable, "tools/mkscenes.py", "near", near], check=True)
    for f in sorted(os.listdir(near)):
        if f.endswith(".scn"):
            one(os.path.join(near, f), f[:-4], os.path.join(near, f[:-4] + ".probe"))
    if JSON_OUT:
        with open(JSON_OUT, "w") as f:
            json.dump(results, f, indent=1)
    print("e2e_accuracy: %d passed, %d failed" % (passed, failed))
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
