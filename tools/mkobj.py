#!/usr/bin/env python3
"""mkobj.py -- writes the OBJ test models the way Blender's OBJ exporter
writes them (header comments, mtllib, o, v with 6 decimals, vt, vn, usemtl,
s off, f in its V/T/N forms; forward -Z, up Y: OBJ (x, y, z) = Blender
(x, z, -y)), so senko-obj2scn is tested on what a modeller produces.

  python3 tools/mkobj.py cubecyl DIR    # DIR/cubecyl.obj + .mtl: a floor slab,
                                        # a box, a 16-sided cylinder (triangulated)
  python3 tools/mkobj.py room DIR       # DIR/room.obj + .mtl: an office corner
                                        # with desks and two tubes (lamp objects)
"""
import math
import os
import sys


class Obj:
    def __init__(self, name):
        self.lines = ["# Blender v2.93.18 OBJ File: '%s.blend'" % name, "# www.blender.org",
                      "mtllib %s.mtl" % name]
        self.nv = self.nvt = self.nvn = 0
        self.mtl = {}

    def v(self, pts):
        """Blender-world points (z up) as OBJ v lines (y up); returns the first index."""
        first = self.nv + 1
        for p in pts:
            self.lines.append("v %.6f %.6f %.6f" % (p[0], p[2], -p[1] + 0.0))
        self.nv += len(pts)
        return first

    def material(self, name, kd):
        self.mtl[name] = kd
        self.lines.append("usemtl %s" % name)
        self.lines.append("s off")

    def write(self, path, name):
        with open(path + ".obj", "w") as f:
            f.write("\n".join(self.lines) + "\n")
        with open(path + ".mtl", "w") as f:
            f.write("# Blender MTL File: '%s.blend'\n# Material Count: %d\n" % (name, len(self.mtl)))
            for m in sorted(self.mtl):
                f.write("\nnewmtl %s\nNs 323.999994\nKa 1.000000 1.000000 1.000000\n"
                        "Kd %.6f %.6f %.6f\nKs 0.500000 0.500000 0.500000\n"
                        "Ke 0.000000 0.000000 0.000000\nNi 1.450000\nd 1.000000\nillum 2\n"
                        % ((m,) + tuple(self.mtl[m])))


def box_pts(lo, hi):
    """8 corners, index 4*xi + 2*yi + zi"""
    return [(x, y, z) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]


# counter-clockwise seen from outside: z max, z min, x max, x min, y max, y min
BOX_FACES = [(1, 5, 7, 3), (0, 2, 6, 4), (4, 6, 7, 5), (0, 1, 3, 2), (2, 3, 7, 6), (0, 4, 5, 1)]


def check_ccw(pts, faces):
    c = [sum(p[i] for p in pts) / len(pts) for i in range(3)]
    for f in faces:
        a, b, d = pts[f[0]], pts[f[1]], pts[f[2]]
        u = [b[i] - a[i] for i in range(3)]
        w = [d[i] - a[i] for i in range(3)]
        n = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]]
        fc = [sum(pts[k][i] for k in f) / len(f) for i in range(3)]
        assert sum(n[i] * (fc[i] - c[i]) for i in range(3)) > 0, f


def cylinder(cx, cy, z0, z1, r, n):
    """Blender's order: bottom, top, bottom, top...; triangles ccw from outside"""
    pts = []
    for k in range(n):
        a = 2 * math.pi * k / n
        pts += [(cx + r * math.cos(a), cy + r * math.sin(a), z0), (cx + r * math.cos(a), cy + r * math.sin(a), z1)]
    tris = []
    for k in range(n):
        b0, t0, b1, t1 = 2 * k, 2 * k + 1, 2 * ((k + 1) % n), 2 * ((k + 1) % n) + 1
        tris += [(b0, b1, t1), (b0, t1, t0)]
    for k in range(1, n - 1):
        tris.append((1, 2 * k + 1, 2 * (k + 1) + 1))
        tris.append((0, 2 * (k + 1), 2 * k))
    check_ccw(pts, tris)
    return pts, tris


def cubecyl(d):
    o = Obj("cubecyl")
    # the floor: absolute indices, V/T/N
    pts = box_pts((-2, -2, -0.05), (2, 2, 0))
    check_ccw(pts, BOX_FACES)
    o.lines.append("o Floor")
    first = o.v(pts)
    for t in ((0, 0), (1, 0), (1, 1), (0, 1)):
        o.lines.append("vt %.6f %.6f" % t)
    for nn in ((0, 1, 0), (0, -1, 0), (1, 0, 0), (-1, 0, 0), (0, 0, 1), (0, 0, -1)):
        o.lines.append("vn %.4f %.4f %.4f" % nn)
    o.material("Floor", (0.7, 0.68, 0.62))
    for k, f in enumerate(BOX_FACES):
        o.lines.append("f " + " ".join("%d/%d/%d" % (first + i, 1 + j, 1 + k) for j, i in enumerate(f)))
    # the box: negative indices, V//N; Blender's duplicate name
    pts = box_pts((-1.2, -0.4, 0), (-0.4, 0.4, 0.8))
    o.lines.append("o Cube.001")
    o.v(pts)
    o.material("Red", (0.8, 0.2, 0.15))
    for k, f in enumerate(BOX_FACES):
        o.lines.append("f " + " ".join("%d//%d" % (i - 8, 1 + k) for i in f))
    # the cylinder: triangulated, plain indices
    pts, tris = cylinder(0.6, 0.1, 0, 1.0, 0.3, 16)
    o.lines.append("o Cylinder")
    first = o.v(pts)
    o.material("Blue", (0.2, 0.3, 0.8))
    for t in tris:
        o.lines.append("f " + " ".join(str(first + i) for i in t))
    o.write(os.path.join(d, "cubecyl"), "cubecyl")


def room(d):
    """An office corner 4.2 x 3.6 m: floor, two walls, two desks with legs
    as one block each, a cabinet, two 1.2 m tubes at 2.6 m (lamp objects:
    thin 16-sided cylinders along x)."""
    o = Obj("room")

    def block(name, lo, hi, mtl):
        pts = box_pts(lo, hi)
        o.lines.append("o " + name)
        o.v(pts)
        o.material(mtl, MTL[mtl])
        for f in BOX_FACES:
            o.lines.append("f " + " ".join(str(i - 8) for i in f))

    MTL = {"Floor": (0.55, 0.5, 0.42), "Wall": (0.8, 0.78, 0.72), "Desk": (0.72, 0.62, 0.45),
           "Cabinet": (0.35, 0.45, 0.55), "Tube": (1, 1, 1)}
    block("Floor", (0, 0, -0.05), (4.2, 3.6, 0), "Floor")
    block("Wall.back", (0, 3.6, 0), (4.2, 3.7, 2.8), "Wall")
    block("Wall.left", (-0.1, 0, 0), (0, 3.7, 2.8), "Wall")
    block("Desk", (0.6, 2.2, 0), (2.2, 3.0, 0.72), "Desk")
    block("Desk.001", (2.6, 2.2, 0), (4.0, 3.0, 0.72), "Desk")
    block("Cabinet", (0.05, 0.6, 0), (0.5, 1.6, 1.1), "Cabinet")
    for k, x0 in enumerate((0.8, 2.8)):
        pts = []
        n = 16
        r = 0.013
        for i in range(n):
            a = 2 * math.pi * i / n
            y, z = 2.6 + r * math.cos(a), 2.6 + r * math.sin(a)
            pts += [(x0, y, z), (x0 + 1.2, y, z)]
        o.lines.append("o Lamp" + ("" if k == 0 else ".%03d" % k))
        first = o.v(pts)
        o.material("Tube", MTL["Tube"])
        for i in range(n):
            a0, b0, a1, b1 = 2 * i, 2 * i + 1, 2 * ((i + 1) % n), 2 * ((i + 1) % n) + 1
            o.lines.append("f %d %d %d %d" % (first + a0, first + a1, first + b1, first + b0))
        o.lines.append("f " + " ".join(str(first + 2 * i) for i in reversed(range(n))))
        o.lines.append("f " + " ".join(str(first + 2 * i + 1) for i in range(n)))
    o.write(os.path.join(d, "room"), "room")


if __name__ == "__main__":
    if len(sys.argv) != 3 or sys.argv[1] not in ("cubecyl", "room"):
        sys.exit(__doc__)
    {"cubecyl": cubecyl, "room": room}[sys.argv[1]](sys.argv[2])
