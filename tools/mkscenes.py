#!/usr/bin/env python3
"""mkscenes.py -- writes senko's shipped scenes (scenes/*.scn) and the
benchmark grids, so every coordinate in them is reproducible.

  python3 tools/mkscenes.py scenes            # the shipped scenes
  python3 tools/mkscenes.py grid N OUT.scn    # N boxes on a floor, two lamps
  python3 tools/mkscenes.py dense N OUT.scn   # N boxes in many penumbrae, two long low lamps
  python3 tools/mkscenes.py near OUTDIR       # lamps 10 mm .. 20 um from a wall, with probe files

All lengths are whole millimetres (the machine's resolution for solids).
Faces of every polyhedron are oriented clockwise seen from outside (the
paper's convention) by construction and checked here.
"""
import math
import os
import sys


def mm(v):
    return round(v * 1000) / 1000


def fmt(v):
    s = "%.3f" % mm(v)
    s = s.rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def vec(p):
    return " ".join(fmt(c) for c in p)


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def dot(a, b):
    return sum(a[i] * b[i] for i in range(3))


class Scene:
    def __init__(self, title):
        self.lines = ["# " + l for l in title.strip().splitlines()] + ["senko 1"]
        self.names = set()

    def add(self, s):
        self.lines.append(s)

    def name(self, n):
        assert n not in self.names, n
        self.names.add(n)
        return n

    def camera(self, eye, look, fov):
        self.add("camera eye %s look %s fov %s" % (vec(eye), vec(look), fmt(fov)))

    def lamp(self, name, a, b, intensity, color=None):
        s = "lamp %s from %s to %s intensity %s" % (self.name(name), vec(a), vec(b), fmt(intensity))
        if color:
            s += " color %s" % " ".join(fmt(c) for c in color)
        self.add(s)

    def lamp_exact(self, name, a, b, intensity, diameter=None):
        """A lamp at full precision (to 0.1 nm: senko holds lamps to 2^-16 mm)."""
        def f(v):
            t = ("%.10f" % v).rstrip("0").rstrip(".")
            return "0" if t in ("-0", "") else t
        s = "lamp %s from %s to %s intensity %s" % (self.name(name), " ".join(f(c) for c in a),
                                                    " ".join(f(c) for c in b), fmt(intensity))
        if diameter is not None:
            s += " diameter %s" % fmt(diameter)
        self.add(s)

    def box(self, name, lo, hi, rgb):
        assert all(lo[i] < hi[i] for i in range(3)), name
        self.add("box %s min %s max %s color %s" % (self.name(name), vec(lo), vec(hi),
                                                   " ".join(fmt(c) for c in rgb)))

    def poly(self, name, verts, faces, rgb):
        verts = [[mm(c) for c in v] for v in verts]
        centre = [sum(v[i] for v in verts) / len(verts) for i in range(3)]
        out = []
        for f in faces:
            p1, p2, p3 = verts[f[0]], verts[f[1]], verts[f[2]]
            n = cross(sub(p1, p2), sub(p3, p2))
            fc = [sum(verts[k][i] for k in f) / len(f) for i in range(3)]
            if dot(n, sub(fc, centre)) < 0:
                f = list(reversed(f))
            out.append(f)
        # convexity and planarity check
        for f in out:
            p1, p2, p3 = verts[f[0]], verts[f[1]], verts[f[2]]
            n = cross(sub(p1, p2), sub(p3, p2))
            ln = math.sqrt(dot(n, n))
            n = [c / ln for c in n]
            for k in f:
                assert abs(dot(sub(verts[k], p1), n)) < 1e-4, (name, "not planar")
            for v in verts:
                assert dot(sub(v, p1), n) < 1e-4, (name, "not convex")
        self.add("polyhedron %s color %s" % (self.name(name), " ".join(fmt(c) for c in rgb)))
        for v in verts:
            self.add("  v %s" % vec(v))
        for f in out:
            self.add("  f %s" % " ".join(str(k + 1) for k in f))

    def prism(self, name, cx, cy, z0, z1, r, n, rgb, phase=0.0):
        """A regular n-gon prism standing on z0 (a bin, a pen holder, a post)."""
        ring = [(cx + r * math.cos(phase + 2 * math.pi * k / n),
                 cy + r * math.sin(phase + 2 * math.pi * k / n)) for k in range(n)]
        verts = [[x, y, z0] for x, y in ring] + [[x, y, z1] for x, y in ring]
        faces = [list(range(n)), list(range(n, 2 * n))]
        faces += [[k, (k + 1) % n, n + (k + 1) % n, n + k] for k in range(n)]
        self.poly(name, verts, faces, rgb)

    def pyramid(self, name, x0, y0, x1, y1, z0, h, rgb):
        verts = [[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0],
                 [(x0 + x1) / 2, (y0 + y1) / 2, z0 + h]]
        faces = [[0, 1, 2, 3], [0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]]
        self.poly(name, verts, faces, rgb)

    def wedge(self, name, x0, y0, x1, y1, z0, h, rgb):
        """A ramp: full height h at y0, zero at y1."""
        verts = [[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0],
                 [x0, y0, z0 + h], [x1, y0, z0 + h]]
        faces = [[0, 1, 2, 3], [0, 1, 5, 4], [1, 2, 5], [0, 3, 4], [3, 2, 5, 4]]
        self.poly(name, verts, faces, rgb)

    def write(self, path):
        self.add("end")
        with open(path, "w") as f:
            f.write("\n".join(self.lines) + "\n")


FLOOR = (0.72, 0.70, 0.64)
WALL = (0.82, 0.80, 0.74)


def fig7_simple(tag, lamp, note):
    s = Scene("""Nishita & Nakamae 1982, Fig. 7 (%s): a simple model -- boxes and a
pyramid on a floor by a wall -- under one 1.2 m fluorescent tube
(40 W, about 3000 lm: I = 3000 / pi^2 / 1.2 = 253 cd/m), %s.""" % (tag, note))
    s.camera((1.6, -3.4, 2.1), (0.0, 1.3, 0.45), 44)
    s.add("exposure 170")
    s.add("gamma 2.2")
    s.add("ambient 4")
    s.add("background 16 20 40")
    s.lamp("tube", lamp[0], lamp[1], 253)
    s.box("floor", (-2.5, -1.5, -0.05), (2.5, 3.0, 0.0), FLOOR)
    s.box("wall", (-2.5, 3.0, 0.0), (2.5, 3.08, 2.6), WALL)
    s.box("crate", (-1.25, 1.35, 0.0), (-0.55, 2.05, 0.7), (0.85, 0.45, 0.30))
    s.box("tower", (0.45, 1.9, 0.0), (0.85, 2.3, 1.15), (0.35, 0.55, 0.85))
    s.box("slab", (0.15, 0.55, 0.0), (1.05, 1.1, 0.25), (0.40, 0.75, 0.40))
    s.pyramid("pyramid", -0.55, 0.25, 0.05, 0.85, 0.0, 0.65, (0.90, 0.80, 0.35))
    return s


def fig7d_room(view):
    s = Scene("""Nishita & Nakamae 1982, Fig. 7 (%s): a furnished room -- floor, two
walls, desk, chair, cabinet, objects on the desk -- under a ceiling
fluorescent tube, 1.2 m, 40 W, about 3000 lm (I = 253 cd/m), 2.6 m up.
Viewpoint %s.""" % (view, "from the front right" if view == "d" else "from the left, higher"))
    if view == "d":
        s.camera((4.6, -1.9, 1.75), (1.5, 2.2, 0.7), 48)
    else:
        s.camera((0.35, -1.6, 2.55), (2.3, 2.9, 0.45), 50)
    s.add("exposure 260")
    s.add("gamma 2.2")
    s.add("ambient 6")
    s.add("background 10 12 24")
    s.lamp("ceiling_tube", (1.3, 2.1, 2.6), (2.5, 2.1, 2.6), 253)
    s.box("floor", (0.0, 0.0, -0.04), (4.2, 4.2, 0.0), FLOOR)
    s.box("back_wall", (0.0, 4.2, 0.0), (4.2, 4.3, 2.7), WALL)
    s.box("left_wall", (-0.1, 0.0, 0.0), (0.0, 4.3, 2.7), (0.78, 0.82, 0.80))
    # desk against the back wall
    wood = (0.62, 0.42, 0.25)
    dx0, dx1, dy0, dy1, top = 1.1, 2.7, 3.35, 4.15, 0.72
    s.box("desk_top", (dx0, dy0, top - 0.04), (dx1, dy1, top), wood)
    for k, (x, y) in enumerate([(dx0, dy0), (dx1 - 0.05, dy0), (dx0, dy1 - 0.05), (dx1 - 0.05, dy1 - 0.05)]):
        s.box("desk_leg%d" % (k + 1), (x, y, 0.0), (x + 0.05, y + 0.05, top - 0.04), (0.30, 0.22, 0.16))
    # chair in front of the desk
    red = (0.75, 0.20, 0.18)
    cx0, cy0, seat = 1.65, 2.5, 0.45
    s.box("chair_seat", (cx0, cy0, seat - 0.04), (cx0 + 0.45, cy0 + 0.45, seat), red)
    s.box("chair_back", (cx0, cy0 - 0.04, seat), (cx0 + 0.45, cy0, seat + 0.45), red)
    for k, (x, y) in enumerate([(cx0, cy0), (cx0 + 0.41, cy0), (cx0, cy0 + 0.41), (cx0 + 0.41, cy0 + 0.41)]):
        s.box("chair_leg%d" % (k + 1), (x, y, 0.0), (x + 0.04, y + 0.04, seat - 0.04), (0.25, 0.25, 0.28))
    # cabinet by the left wall
    s.box("cabinet", (0.0, 2.0, 0.0), (0.5, 2.9, 1.3), (0.55, 0.60, 0.68))
    # objects on the desk
    s.box("monitor", (1.55, 3.85, top), (2.1, 4.0, top + 0.38), (0.12, 0.12, 0.14))
    s.box("books", (2.25, 3.5, top), (2.55, 3.75, top + 0.12), (0.20, 0.45, 0.70))
    s.prism("pen_holder", 1.3, 3.55, top, top + 0.13, 0.045, 6, (0.85, 0.75, 0.25))
    s.pyramid("paperweight", 2.3, 3.9, 2.45, 4.05, top, 0.1, (0.35, 0.75, 0.55))
    s.prism("bin", 3.2, 3.7, 0.0, 0.35, 0.16, 8, (0.45, 0.50, 0.45), phase=math.pi / 8)
    return s


def office30():
    s = Scene("""An office with two ceiling tubes of different colours and 30+
objects: desks, chairs, cabinets, shelves -- many overlapping penumbrae.""")
    s.camera((6.2, -2.4, 2.8), (2.6, 2.6, 0.5), 50)
    s.add("exposure 300")
    s.add("gamma 2.2")
    s.add("ambient 5")
    s.lamp("tube_warm", (1.0, 1.6, 2.7), (2.2, 1.6, 2.7), 253, (1.0, 0.86, 0.70))
    s.lamp("tube_cool", (2.8, 3.2, 2.7), (4.0, 3.2, 2.7), 253, (0.80, 0.90, 1.0))
    s.box("floor", (0.0, 0.0, -0.04), (5.2, 5.0, 0.0), FLOOR)
    s.box("back_wall", (0.0, 5.0, 0.0), (5.2, 5.1, 2.8), WALL)
    s.box("left_wall", (-0.1, 0.0, 0.0), (0.0, 5.1, 2.8), (0.78, 0.82, 0.80))
    n = 3
    for d, (x0, y0) in enumerate([(0.8, 3.9), (2.9, 3.9), (1.2, 1.2)]):
        top = 0.72
        s.box("desk%d_top" % d, (x0, y0, top - 0.04), (x0 + 1.4, y0 + 0.7, top), (0.62, 0.42, 0.25))
        s.box("desk%d_side_l" % d, (x0, y0, 0.0), (x0 + 0.04, y0 + 0.7, top - 0.04), (0.4, 0.3, 0.2))
        s.box("desk%d_side_r" % d, (x0 + 1.36, y0, 0.0), (x0 + 1.4, y0 + 0.7, top - 0.04), (0.4, 0.3, 0.2))
        s.box("chair%d_seat" % d, (x0 + 0.5, y0 - 0.6, 0.41), (x0 + 0.95, y0 - 0.15, 0.45), (0.2, 0.3, 0.7))
        s.box("chair%d_back" % d, (x0 + 0.5, y0 - 0.64, 0.45), (x0 + 0.95, y0 - 0.6, 0.9), (0.2, 0.3, 0.7))
        s.prism("chair%d_post" % d, x0 + 0.725, y0 - 0.375, 0.0, 0.41, 0.03, 6, (0.25, 0.25, 0.28))
        s.box("monitor%d" % d, (x0 + 0.45, y0 + 0.5, top), (x0 + 1.0, y0 + 0.6, top + 0.36), (0.1, 0.1, 0.12))
        n += 7
    s.box("cabinet1", (0.0, 0.3, 0.0), (0.5, 1.1, 1.4), (0.55, 0.60, 0.68))
    s.box("cabinet2", (4.6, 4.4, 0.0), (5.2, 5.0, 1.1), (0.55, 0.60, 0.68))
    for k in range(4):
        s.box("shelf%d" % k, (0.0, 1.6, 0.35 + 0.45 * k), (0.35, 2.8, 0.38 + 0.45 * k), (0.7, 0.55, 0.35))
    s.box("shelf_side1", (0.0, 1.56, 0.0), (0.35, 1.6, 1.8), (0.6, 0.45, 0.3))
    s.box("shelf_side2", (0.0, 2.8, 0.0), (0.35, 2.84, 1.8), (0.6, 0.45, 0.3))
    s.prism("plant_pot", 4.6, 0.6, 0.0, 0.4, 0.18, 8, (0.6, 0.35, 0.2))
    s.pyramid("plant", 4.42, 0.42, 4.78, 0.78, 0.4, 0.8, (0.2, 0.6, 0.25))
    s.prism("bin", 3.5, 1.5, 0.0, 0.32, 0.15, 8, (0.45, 0.5, 0.45))
    s.wedge("ramp", 3.6, 0.2, 4.2, 0.9, 0.0, 0.25, (0.7, 0.7, 0.2))
    s.pyramid("lamp_shade", 1.45, 1.45, 1.65, 1.65, 0.72, 0.25, (0.9, 0.9, 0.8))
    return s


def grid(n, path):
    """n boxes on a floor in a square-ish grid, two lamps (make bench)."""
    side = max(1, math.ceil(math.sqrt(n)))
    pitch = 0.3
    span = side * pitch
    s = Scene("A benchmark grid of %d boxes under two lamps (tools/mkscenes.py grid)." % n)
    s.camera((span / 2 + span * 0.9, -span * 0.9 - 1, span * 0.8 + 1.5), (span / 2, span / 2, 0), 50)
    s.add("exposure %d" % 300)
    h = max(2.0, span * 0.6)
    s.lamp("lamp1", (span * 0.2, span * 0.35, h), (span * 0.45, span * 0.35, h), 253)
    s.lamp("lamp2", (span * 0.55, span * 0.65, h), (span * 0.8, span * 0.65, h), 253, (0.9, 0.95, 1.0))
    s.box("floor", (-0.3, -0.3, -0.04), (span + 0.3, span + 0.3, 0), FLOOR)
    k = 0
    for j in range(side):
        for i in range(side):
            if k == n:
                break
            x, y = i * pitch + 0.08, j * pitch + 0.08
            hgt = 0.08 + 0.04 * ((i * 7 + j * 3) % 5)
            s.box("b%d" % k, (x, y, 0), (x + 0.14, y + 0.14, hgt),
                  (0.3 + 0.1 * (i % 5), 0.4 + 0.1 * (j % 4), 0.6))
            k += 1
    s.write(path)


def dense(n, path):
    """n boxes at a 0.5 m pitch on a floor (heights 0.1-0.55 m) under two
    lamps 5 m long hung low (2.2-2.7 m), crossing over the grid's centre:
    every box stands in several penumbrae (the penumbra of a 0.5 m box
    reaches about 1.3 m along a lamp), whatever n is.  The lamps keep their
    length for every n, so the density of penumbrae around a box is the
    same from 16 boxes to 256 (make bench's grid-dense family)."""
    side = max(1, math.ceil(math.sqrt(n)))
    pitch, foot = 0.5, 0.3
    span = side * pitch
    c = span / 2
    s = Scene("A dense grid of %d boxes under two long, low lamps crossing over it\n"
              "(tools/mkscenes.py dense): every box stands in several penumbrae." % n)
    s.camera((c + span * 0.45 + 0.8, c - span * 0.6 - 1.0, span * 0.4 + 1.8), (c, c - span * 0.05, 0), 50)
    s.add("exposure 220")
    s.add("gamma 2.2")
    s.add("ambient 4")
    a = math.radians(25)
    dx, dy = 2.5 * math.cos(a), 2.5 * math.sin(a)
    s.lamp("lamp1", (c - dx, c - dy, 2.2), (c + dx, c + dy, 2.45), 253)
    s.lamp("lamp2", (c - dy, c + dx, 2.7), (c + dy, c - dx, 2.45), 253, (0.9, 0.95, 1.0))
    s.box("floor", (-0.5, -0.5, -0.04), (span + 0.5, span + 0.5, 0), FLOOR)
    k = 0
    for j in range(side):
        for i in range(side):
            if k == n:
                break
            x, y = i * pitch + (pitch - foot) / 2, j * pitch + (pitch - foot) / 2
            hgt = 0.1 + 0.05 * ((i * 7 + j * 3) % 10)
            s.box("b%d" % k, (x, y, 0), (x + foot, y + foot, hgt),
                  (0.3 + 0.1 * (i % 5), 0.4 + 0.1 * (j % 4), 0.6))
            k += 1
    s.write(path)


def random_scene(seed, path):
    """A random scene for accuracy tests: 2-7 solids (boxes, prisms,
    pyramids, wedges, some resting on others or floating) on a floor by a
    wall, 1-3 lamps of random orientation and colour, a random camera."""
    import random
    rnd = random.Random(seed)
    s = Scene("Random accuracy scene, seed %d (tools/mkscenes.py random)." % seed)
    eye = (rnd.uniform(-2.5, 2.5), rnd.uniform(-4.5, -2.5), rnd.uniform(0.8, 3.2))
    s.camera(eye, (rnd.uniform(-0.4, 0.4), rnd.uniform(0.8, 1.8), rnd.uniform(0.0, 0.6)), rnd.uniform(35, 60))
    s.add("exposure %d" % rnd.choice([120, 200, 300]))
    if rnd.random() < 0.5:
        s.add("gamma 2.2")
    if rnd.random() < 0.5:
        s.add("ambient %d" % rnd.randint(1, 10))
    for k in range(rnd.randint(1, 3)):
        c = (rnd.uniform(-1.2, 1.2), rnd.uniform(0.2, 2.2), rnd.uniform(1.2, 2.6))
        a, b = rnd.uniform(0, math.pi), rnd.uniform(-0.7, 0.7)
        L = rnd.uniform(0.3, 1.5)
        d = (math.cos(a) * math.cos(b) * L / 2, math.sin(a) * math.cos(b) * L / 2, math.sin(b) * L / 2)
        col = None if rnd.random() < 0.5 else tuple(round(rnd.uniform(0.5, 1.0), 2) for _ in range(3))
        s.lamp("lamp%d" % k, [c[i] - d[i] for i in range(3)], [c[i] + d[i] for i in range(3)],
               rnd.choice([120, 253, 400]), col)
    s.box("floor", (-3, -1.5, -0.05), (3, 3.5, 0), FLOOR)
    s.box("wall", (-3, 3.5, 0), (3, 3.6, 2.8), WALL)
    for k in range(rnd.randint(2, 7)):
        x, y = rnd.uniform(-1.6, 1.4), rnd.uniform(-0.2, 2.6)
        z0 = 0.0 if rnd.random() < 0.75 else rnd.uniform(0.2, 1.0)
        w, dd, h = rnd.uniform(0.1, 0.6), rnd.uniform(0.1, 0.6), rnd.uniform(0.1, 0.9)
        col = tuple(round(rnd.uniform(0.2, 0.95), 2) for _ in range(3))
        kind = rnd.choice(["box", "box", "prism", "pyramid", "wedge"])
        n = "o%d" % k
        if kind == "box":
            s.box(n, (x, y, z0), (x + w, y + dd, z0 + h), col)
        elif kind == "prism":
            s.prism(n, x, y, z0, z0 + h, w / 2, rnd.randint(3, 9), col, phase=rnd.uniform(0, 1))
        elif kind == "pyramid":
            s.pyramid(n, x, y, x + w, y + dd, z0, h, col)
        else:
            s.wedge(n, x, y, x + w, y + dd, z0, h, col)
    s.write(path)


def hard_cases(out):
    """One scene per hard case of the shadow method (tests/accuracy.py
    compares each with senko-ref)."""
    os.makedirs(out, exist_ok=True)

    def base(title, eye=(1.8, -3.2, 2.3), look=(0.0, 1.0, 0.4)):
        s = Scene(title)
        s.camera(eye, look, 50)
        s.add("exposure 200")
        s.add("gamma 2.2")
        s.add("ambient 3")
        return s

    def room(s):
        s.box("floor", (-2.5, -1.5, -0.05), (2.5, 3.0, 0.0), FLOOR)
        s.box("wall", (-2.5, 3.0, 0.0), (2.5, 3.08, 2.6), WALL)

    cases = {}
    s = base("Hard case: the lamp's line runs through an object (case B).")
    s.lamp("tube", (-1.2, 1.0, 0.5), (0.2, 1.0, 0.5), 253)
    room(s)
    s.box("pierced", (-0.2, 0.8, 0.3), (0.5, 1.2, 0.7), (0.8, 0.5, 0.3))
    s.box("cube", (0.9, 1.4, 0.0), (1.3, 1.8, 0.4), (0.3, 0.5, 0.8))
    cases["lamp_through_object"] = s
    s = base("Hard case: the lamp parallel to edges (several critical vertices) and coplanar with a face.")
    s.lamp("tube", (-0.6, 0.6, 0.8), (0.6, 0.6, 0.8), 253)
    room(s)
    s.box("coplanar_top", (-0.4, 1.0, 0.0), (0.3, 1.5, 0.8), (0.4, 0.7, 0.4))
    s.box("parallel", (0.6, 0.1, 0.0), (1.2, 0.4, 0.45), (0.8, 0.4, 0.4))
    cases["lamp_parallel_coplanar"] = s
    s = base("Hard case: a lamp end 2 mm from an object, and a lamp end closer to the floor than the occluder's top.")
    s.lamp("tube", (-0.9, 0.9, 0.25), (0.198, 0.9, 0.25), 253)
    room(s)
    s.box("touched", (0.2, 0.7, 0.0), (0.7, 1.1, 0.9), (0.7, 0.7, 0.3))
    s.prism("post", -0.4, 1.6, 0.0, 1.2, 0.08, 6, (0.5, 0.3, 0.6))
    cases["lamp_touching_low"] = s
    s = base("Hard case: an object between the lamp and the wall, objects resting on the floor (contact shadows).",
             eye=(0.3, -2.5, 1.6), look=(0.0, 2.5, 0.9))
    s.lamp("tube", (-0.5, 1.2, 1.8), (0.5, 1.2, 1.8), 253)
    room(s)
    s.box("screen", (-0.5, 2.2, 0.6), (0.5, 2.3, 1.6), (0.9, 0.9, 0.9))
    s.box("rest1", (-1.2, 1.5, 0.0), (-0.8, 1.9, 0.3), (0.8, 0.3, 0.3))
    s.pyramid("rest2", 0.8, 1.4, 1.2, 1.8, 0.0, 0.4, (0.3, 0.7, 0.3))
    cases["between_lamp_and_wall"] = s
    s = base("Hard case: many overlapping penumbrae from a cluster of objects.")
    s.lamp("tube", (-0.6, 0.5, 1.6), (0.6, 1.3, 1.6), 253)
    room(s)
    k = 0
    for i in range(4):
        for j in range(3):
            x, y = -0.7 + 0.32 * i, 0.4 + 0.35 * j
            s.box("c%d" % k, (x, y, 0.0), (x + 0.16, y + 0.12, 0.15 + 0.1 * ((i + j) % 3)),
                  (0.3 + 0.15 * i, 0.4 + 0.2 * j, 0.6))
            k += 1
    s.prism("hub", 0.0, 0.9, 0.5, 0.9, 0.1, 5, (0.8, 0.8, 0.3))
    cases["many_penumbrae"] = s
    s = base("Hard case: two lamps of different colours crossing each other's shadows.")
    s.lamp("warm", (-1.0, 0.2, 1.5), (-1.0, 1.4, 1.5), 253, (1.0, 0.75, 0.5))
    s.lamp("cool", (0.4, 1.6, 1.4), (1.4, 1.6, 1.4), 253, (0.5, 0.75, 1.0))
    room(s)
    s.box("block", (-0.3, 0.6, 0.0), (0.2, 1.1, 0.5), (0.8, 0.8, 0.8))
    s.prism("column", 0.6, 0.6, 0.0, 0.8, 0.1, 8, (0.7, 0.7, 0.7))
    cases["two_lamps_crossing"] = s
    s = base("Hard case: faces lit by a clipped lamp (class b) that are also in penumbra.")
    s.lamp("tube", (-0.2, 0.2, 0.6), (-0.2, 1.4, 0.6), 253)
    room(s)
    s.box("cut", (-0.7, 0.8, 0.0), (0.3, 1.0, 1.0), (0.7, 0.5, 0.4))   # the lamp crosses its faces' planes
    s.box("caster", (-0.1, 0.3, 0.35), (0.1, 0.5, 0.45), (0.3, 0.4, 0.8))
    cases["class_b_in_penumbra"] = s
    for name, sc in cases.items():
        sc.write(os.path.join(out, "hard_%s.scn" % name))


NEAR_DIST = [("10mm", 0.01), ("1mm", 0.001), ("100um", 0.0001), ("20um", 0.00002)]


def near_scenes(out):
    """Lamps close to a receiving plane (tests/accuracy.py): for each
    distance d, a tube parallel to an upright wall (par), one parallel to a
    wall leaning back at 3:4 (tilt: a polyhedron face, normal (0, -0.8,
    0.6)), and one whose near end is d from the upright wall and its far
    end 0.3 m off it (end).  The tube is not drawn (diameter 0: it would
    hide the wall it nearly touches).  E on the wall scales with d, so the
    exposure does too.  Also writes NAME.probe: lux-meter points on the
    wall's face exactly (on the 2^-16 m grid), from 20 um to 1 m off the
    lamp's foot and near its ends."""
    os.makedirs(out, exist_ok=True)
    q = lambda v: round(v * 65536) / 65536
    for tag, d in NEAR_DIST:
        expo = max(round(11244 * d, 4), 0.0002)
        # an upright wall, the lamp parallel to it
        for kind in ("par", "end"):
            s = Scene("Near-plane lamp (%s): a tube %s from an upright wall%s." % (
                kind, tag, "" if kind == "par" else " at its near end, 0.3 m at its far end"))
            s.camera((0.5, 0.9, 1.25), (0.0, 3.0, 1.7), 60)
            s.add("exposure %s" % fmt(expo) if expo >= 0.001 else "exposure %.4f" % expo)
            s.add("gamma 2.2")
            y2 = 3.0 - d if kind == "par" else 2.7
            s.lamp_exact("tube", (-0.6, 3.0 - d, 1.8), (0.6, y2, 1.8), 253, diameter=0)
            s.box("floor", (-2.0, -1.0, -0.05), (2.0, 3.0, 0.0), FLOOR)
            s.box("wall", (-2.0, 3.0, 0.0), (2.0, 3.1, 2.6), WALL)
            s.box("block", (0.3, 2.6, 0.0), (0.6, 2.9, 0.5), (0.6, 0.5, 0.4))
            s.write(os.path.join(out, "near_%s_%s.scn" % (kind, tag)))
            with open(os.path.join(out, "near_%s_%s.probe" % (kind, tag)), "w") as f:
                for x in (-0.7, -0.6, -0.59, 0.0, 0.3, 0.6, 0.61):
                    for dz in (0.0, 2e-5, 5e-5, 1e-4, 3e-4, 1e-3, 1e-2, 0.1, -0.5, -1.0):
                        f.write("%.16f %.16f %.16f 0 -1 0\n" % (q(x), 3.0, q(1.8 + dz)))
        # a wall leaning back: y = 3 + 0.75 z, outward normal (0, -0.8, 0.6)
        s = Scene("Near-plane lamp (tilt): a tube %s from a wall leaning back at 3:4." % tag)
        s.camera((0.5, 1.0, 2.3), (0.0, 3.9, 1.2), 60)
        s.add("exposure %s" % fmt(expo) if expo >= 0.001 else "exposure %.4f" % expo)
        s.add("gamma 2.2")
        n = (0.0, -0.8, 0.6)
        a = [(-0.6 + d * n[0]), 3.9 + d * n[1], 1.2 + d * n[2]]
        b = [(0.6 + d * n[0]), 3.9 + d * n[1], 1.2 + d * n[2]]
        s.lamp_exact("tube", a, b, 253, diameter=0)
        s.box("floor", (-2.0, -1.0, -0.05), (2.0, 3.0, 0.0), FLOOR)
        v = [[-1.5, 3.0, 0.0], [1.5, 3.0, 0.0], [1.5, 4.5, 2.0], [-1.5, 4.5, 2.0],
             [-1.5, 4.7, 0.0], [1.5, 4.7, 0.0], [1.5, 4.7, 2.0], [-1.5, 4.7, 2.0]]
        fcs = [[0, 1, 2, 3], [4, 5, 6, 7], [0, 1, 5, 4], [3, 2, 6, 7], [0, 3, 7, 4], [1, 2, 6, 5]]
        s.poly("slope", v, fcs, WALL)
        s.write(os.path.join(out, "near_tilt_%s.scn" % tag))
        with open(os.path.join(out, "near_tilt_%s.probe" % tag), "w") as f:
            # z on a 2^-14 grid puts y = 3 + 0.75 z on the 2^-16 grid: on the plane exactly
            for x in (-0.7, -0.6, 0.0, 0.3, 0.61):
                for dz in (0.0, 1.6e-5, 4.8e-5, 1e-4, 3e-4, 1e-3, 1e-2, 0.1, -0.5, 0.6):
                    z = round((1.2 + dz) * 16384) / 16384
                    f.write("%.16f %.16f %.16f 0 -0.8 0.6\n" % (q(x), 3.0 + 0.75 * z, z))


def main():
    if len(sys.argv) >= 2 and sys.argv[1].startswith("-"):
        # an option is not a directory to write the scenes into
        print(__doc__.strip())
        sys.exit(0 if sys.argv[1] in ("-h", "--help") else 1)
    if len(sys.argv) >= 2 and sys.argv[1] == "near":
        near_scenes(sys.argv[2])
        return
    if len(sys.argv) >= 2 and sys.argv[1] == "hard":
        hard_cases(sys.argv[2])
        return
    if len(sys.argv) >= 2 and sys.argv[1] == "grid":
        grid(int(sys.argv[2]), sys.argv[3])
        return
    if len(sys.argv) >= 2 and sys.argv[1] == "dense":
        dense(int(sys.argv[2]), sys.argv[3])
        return
    if len(sys.argv) >= 2 and sys.argv[1] == "random":
        random_scene(int(sys.argv[2]), sys.argv[3])
        return
    out = sys.argv[1] if len(sys.argv) > 1 else "scenes"
    os.makedirs(out, exist_ok=True)
    h = 2.2
    fig7_simple("a", ((-0.15, 0.35, h), (-0.15, 1.55, h)),
                "parallel to the floor and perpendicular to the wall").write(os.path.join(out, "fig7a.scn"))
    fig7_simple("b", ((-0.15, 0.95, 1.25), (-0.15, 0.95, 2.45)),
                "perpendicular to the floor").write(os.path.join(out, "fig7b.scn"))
    d = 0.6 / math.sqrt(2)
    fig7_simple("c", ((-0.15 - d, 0.95 - d, h), (-0.15 + d, 0.95 + d, h)),
                "parallel to the floor at 45 degrees to the wall").write(os.path.join(out, "fig7c.scn"))
    fig7d_room("d").write(os.path.join(out, "fig7d.scn"))
    fig7d_room("e").write(os.path.join(out, "fig7e.scn"))
    office30().write(os.path.join(out, "office30.scn"))


if __name__ == "__main__":
    main()
