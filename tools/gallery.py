#!/usr/bin/env python3
"""gallery.py [BUILD] -- renders docs/gallery/ with the firmware on the
emulated machine (BUILD/senko-emu, default build/):

  fig7a..fig7e, office30   512x512, shown at 256x256 (each pixel the mean of
                           a 2x2 block, rounded)
  fig7d-512                fig7d at full size
  room, room-falsecolor    scenes/room.obj through senko-obj2scn, the normal
                           view at 256x256 and the false-colour view (scale
                           150 lux, 8 lines) at full size, so its legend reads

Run from the top of the tree after a build; it rewrites the PNGs.
"""
import os
import struct
import subprocess
import sys
import tempfile
import zlib

BUILD = sys.argv[1] if len(sys.argv) > 1 else "build"
EMU = os.path.join(BUILD, "senko-emu")
O2S = os.path.join(BUILD, "senko-obj2scn")
OUT = os.path.join("docs", "gallery")
TMP = tempfile.mkdtemp(prefix="senko-gallery-")


def render(scene, *opts):
    ppm = os.path.join(TMP, "f.ppm")
    subprocess.run([EMU, scene, "-o", ppm] + list(opts), check=True, stderr=subprocess.DEVNULL)
    return open(ppm, "rb").read()[-512 * 512 * 3:]


def half(px):
    out = bytearray(256 * 256 * 3)
    for y in range(256):
        for x in range(256):
            for c in range(3):
                s = sum(px[((2 * y + dy) * 512 + 2 * x + dx) * 3 + c] for dy in (0, 1) for dx in (0, 1))
                out[(y * 256 + x) * 3 + c] = (s + 2) // 4
    return bytes(out)


def png(path, w, h, px):
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xFFFFFFFF)
    raw = b"".join(b"\0" + px[y * w * 3:(y + 1) * w * 3] for y in range(h))
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
                chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))
    print("wrote", path)


def main():
    for n in ("fig7a", "fig7b", "fig7c", "fig7d", "fig7e", "office30"):
        px = render(os.path.join("scenes", n + ".scn"))
        png(os.path.join(OUT, n + ".png"), 256, 256, half(px))
        if n == "fig7d":
            png(os.path.join(OUT, "fig7d-512.png"), 512, 512, px)
    room = os.path.join(TMP, "room.scn")
    subprocess.run([O2S, "scenes/room.obj", "-o", room], check=True)
    png(os.path.join(OUT, "room.png"), 256, 256, half(render(room)))
    png(os.path.join(OUT, "room-falsecolor.png"), 512, 512,
        render(room, "--view", "falsecolor", "--scale", "150"))


if __name__ == "__main__":
    main()
