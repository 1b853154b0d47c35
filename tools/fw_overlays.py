#!/usr/bin/env python3
"""fw_overlays.py -- the 68020 image's linker script, with its code cut into
overlays by reachability (docs/machine.md, "The image").

  python3 tools/fw_overlays.py OUT.ld OBJ...

The objects are the firmware built for the 68020 with -ffunction-sections
-fdata-sections, so every function and every table is a section of its own.
The relocations give the graph: section A refers to section B.  Each phase
of fw_main has roots (the functions fw_main calls for it, or, for the band
overlay, the one its manager shd_band_load calls); every section
reached from exactly one phase's roots goes into that phase's overlay,
everything reached from the resident roots (start-up, fw_main, the hw_*
layer) or from more than one phase stays resident.  Traversal from the
resident roots stops at the phase roots: fw_main calls them only after
hw_overlay() has brought their overlay into core.

The partition is checked before the script is written: no resident section
other than fw_main's may refer to an overlay section, and overlay sections
of different overlays never refer to each other (the script's NOCROSSREFS
makes the linker check that again).  A violation is an error naming both
sections, so a change that would make resident code call into an overlay
cannot link.

The overlays run at one core address, __ovl_base, and are stored on the
drum (their load addresses, from HW68_DRUM_LMA).  __ovl_table holds, per
overlay, its drum word address and length in words (firmware/m68k/hw68k.c).
"""
import os
import struct
import sys

# fw_main's phases (firmware/main.c) and the functions it calls in each;
# the order is HW_OV_* (firmware/hw.h)
OVERLAYS = [
    ("read", ["scn_read", "vw_setup", "cls_prepare", "shd_prepare"]),
    ("pass1", ["hsr_pass1"]),
    ("pass2", ["shade_pass2", "prb_run", "prb_grid"]),
    ("band", ["loop_band"]),
]
# The overlay managers: resident functions that may call into an overlay,
# having brought it into core (fw_main for the phases; shd_band_load for the
# band overlay, which it calls from pass 2 and gives pass 2 back after).
MANAGERS = ["fw_main", "shd_band_load"]
RESIDENT_ROOTS = ["_start"] + MANAGERS
RESIDENT_FILES = ["crt0.o", "hw68k.o", "mem68k.o", "p128.o"]  # the board layer: all resident
DRUM_LMA = 0x10000000  # load addresses of overlays: the drum, not core

SHF_ALLOC = 2
SHT_SYMTAB, SHT_RELA, SHT_REL, SHT_NOBITS = 2, 4, 9, 8


class Obj:
    def __init__(self, path):
        self.path = path
        self.name = os.path.basename(path)
        d = open(path, "rb").read()
        if d[:4] != b"\x7fELF" or d[4] != 1 or d[5] != 2:
            raise SystemExit("fw_overlays: %s: not a 32-bit big-endian ELF object" % path)
        shoff, = struct.unpack_from(">I", d, 32)
        shentsize, shnum, shstrndx = struct.unpack_from(">HHH", d, 46)
        secs = []
        for i in range(shnum):
            f = struct.unpack_from(">IIIIIIIIII", d, shoff + i * shentsize)
            secs.append(f)
        strtab_off = secs[shstrndx][4]

        def cstr(off):
            e = d.index(b"\0", off)
            return d[off:e].decode()
        self.secnames = [cstr(strtab_off + s[0]) for s in secs]
        self.alloc = {}  # section index -> (name, size)
        for i, s in enumerate(secs):
            if s[2] & SHF_ALLOC and s[5] > 0:
                self.alloc[i] = (self.secnames[i], s[5])
        self.syms = []  # (name, shndx, bind)
        symtab = [i for i, s in enumerate(secs) if s[1] == SHT_SYMTAB]
        for si in symtab:
            s = secs[si]
            strsec = secs[s[6]]
            for k in range(s[5] // 16):
                nm, val, size, info, other, shndx = struct.unpack_from(">IIIBBH", d, s[4] + 16 * k)
                self.syms.append((cstr(strsec[4] + nm), shndx, info >> 4))
        self.refs = {}  # section index -> set of symbol indices referenced
        for s in secs:
            if s[1] in (SHT_RELA, SHT_REL):
                target = s[7]
                ent = 12 if s[1] == SHT_RELA else 8
                out = self.refs.setdefault(target, set())
                for k in range(s[5] // ent):
                    _, info = struct.unpack_from(">II", d, s[4] + ent * k)
                    out.add(info >> 8)


def main():
    if len(sys.argv) < 3:
        raise SystemExit("usage: fw_overlays.py OUT.ld OBJ...")
    out_path, paths = sys.argv[1], sys.argv[2:]
    objs = [Obj(p) for p in paths]
    # global definitions
    glob = {}
    for o in objs:
        for name, shndx, bind in o.syms:
            if bind in (1, 2) and 0 < shndx < 0xFF00 and shndx in o.alloc:
                glob[name] = (o.name, shndx)
    # the graph: node = (object, section index)
    edges = {}
    for o in objs:
        for sec in o.alloc:
            tgt = set()
            for symi in o.refs.get(sec, ()):
                name, shndx, bind = o.syms[symi]
                if 0 < shndx < 0xFF00:
                    if shndx in o.alloc:
                        tgt.add((o.name, shndx))
                elif name in glob:
                    tgt.add(glob[name])
                # else: libgcc or a linker symbol -- resident
            tgt.discard((o.name, sec))
            edges[(o.name, sec)] = tgt
    byname = {o.name: o for o in objs}

    def node_of(sym):
        if sym not in glob:
            raise SystemExit("fw_overlays: root %s is not defined in the objects" % sym)
        return glob[sym]

    def label(n):
        o = byname[n[0]]
        return "%s(%s)" % (n[0], o.alloc[n[1]][0])

    ov_roots = {}
    for k, (_, roots) in enumerate(OVERLAYS):
        for r in roots:
            ov_roots[node_of(r)] = k

    def reach(starts, stop):
        seen, todo = set(), list(starts)
        while todo:
            n = todo.pop()
            if n in seen:
                continue
            seen.add(n)
            for t in edges.get(n, ()):
                if t not in seen and t not in stop:
                    todo.append(t)
        return seen

    res_starts = [node_of(r) for r in RESIDENT_ROOTS]
    for o in objs:
        if o.name in RESIDENT_FILES:
            res_starts += [(o.name, s) for s in o.alloc]
    resident = reach(res_starts, set(ov_roots))
    owners = {}
    for k, (_, roots) in enumerate(OVERLAYS):
        starts = [node_of(r) for r in roots]
        for n in reach(starts, set(t for t in ov_roots if ov_roots[t] != k)):
            owners.setdefault(n, set()).add(k)
    place = {}
    for n, ks in owners.items():
        if n in resident or len(ks) > 1:
            place[n] = None
        else:
            place[n] = next(iter(ks))
    for n in resident:
        place[n] = None
    # soundness: sharing made some nodes resident; their references must be
    # resident too (a shared node's children are reached from the same
    # overlays, so they are shared or resident), and only the managers may
    # refer to an overlay root.
    managers = set(node_of(x) for x in MANAGERS)
    errors = []
    for n, p in place.items():
        for t in edges.get(n, ()):
            pt = place.get(t)
            if p is None and pt is not None and n not in managers:
                errors.append("resident %s refers to %s in overlay %s" %
                              (label(n), label(t), OVERLAYS[pt][0]))
            if p is not None and pt is not None and p != pt:
                errors.append("%s (overlay %s) refers to %s (overlay %s)" %
                              (label(n), OVERLAYS[p][0], label(t), OVERLAYS[pt][0]))
    for r, k in ov_roots.items():
        if place.get(r) != k:
            errors.append("phase root %s is shared with another phase" % label(r))
    if errors:
        raise SystemExit("fw_overlays: the overlay partition is unsound:\n  " + "\n  ".join(errors))

    def spec(nodes):
        lines = []
        for n in sorted(nodes, key=lambda n: (n[0], byname[n[0]].alloc[n[1]][0])):
            lines.append("        *%s(%s)" % (n[0], byname[n[0]].alloc[n[1]][0]))
        return "\n".join(lines)

    ov_nodes = [[n for n, p in place.items() if p == k] for k in range(len(OVERLAYS))]
    sizes = [sum(byname[n[0]].alloc[n[1]][1] for n in ns) for ns in ov_nodes]
    res_size = sum(byname[n[0]].alloc[n[1]][1] for n, p in place.items() if p is None)
    def is_text(n):
        return byname[n[0]].alloc[n[1]][0].startswith(".text")
    ovl = []
    for k, (name, _) in enumerate(OVERLAYS):
        text = [n for n in ov_nodes[k] if is_text(n)]
        tabs = [n for n in ov_nodes[k] if not is_text(n)]
        ovl.append("        .ovl_%s {\n%s\n            . = ALIGN(2);\n            __ovl_%s_text_end = .;\n"
                   "%s\n            . = ALIGN(2);\n        }" % (name, spec(text), name, spec(tabs)))
    table = "\n".join("        LONG((LOADADDR(.ovl_%s) - 0x%X) / 2) LONG(SIZEOF(.ovl_%s) / 2)" %
                      (name, DRUM_LMA, name) for name, _ in OVERLAYS)
    res_nodes = [n for n, p in place.items() if p is None and byname[n[0]].name not in ("crt0.o",)]
    res_text = spec([n for n in res_nodes if is_text(n)])
    res_tabs = spec([n for n in res_nodes if not is_text(n)])
    code_ends = ["ADDR(.text) + SIZEOF(.text)"] + ["__ovl_%s_text_end" % name for name, _ in OVERLAYS]
    code_end = code_ends[0]
    for e in code_ends[1:]:
        code_end = "MAX(%s, %s)" % (code_end, e)
    # ld gives an input section to the first statement that matches it, in
    # script order, so every resident section is named before the overlays
    # and a catch-all after them must come out empty.  Layout: vectors,
    # resident code and tables, the overlay region (each overlay: its code,
    # then its tables), then -- on a fresh page when the last page would
    # hold code -- the stack: a page that holds both code and the stack
    # would make the emulator re-check its translated code on every push.
    script = """/* senko-fw.ld -- written by tools/fw_overlays.py from the firmware objects;
 * do not edit.  Resident %d bytes (before libgcc); overlays: %s. */
OUTPUT_FORMAT("elf32-m68k")
OUTPUT_ARCH(m68k)
ENTRY(_start)
SECTIONS
{
    . = 0;
    .vectors : { KEEP(*(.vectors)) }
    .text : AT (ADDR(.text)) {
        *crt0.o(.text .text.*)
%s
        *libgcc.a:*(.text .text.*)
        . = ALIGN(2);
    }
    .rodata : AT (ADDR(.rodata)) {
%s
        *libgcc.a:*(.rodata .rodata.*)
        . = ALIGN(2);
        __ovl_table = .;
%s
    }
    . = ALIGN(2);
    __ovl_base = .;
    OVERLAY : NOCROSSREFS AT (0x%X)
    {
%s
    }
    . = ALIGN(2);
    __ovl_end = .;
%s
    .rest : AT (ADDR(.rest)) { *(.text .text.* .rodata .rodata.*) }
    ASSERT(SIZEOF(.rest) == 0, "fw_overlays: code or tables neither resident nor in an overlay")
    .data : AT (ADDR(.data)) { *(.data .data.*) }
    .bss : AT (ADDR(.bss)) { *(.bss .bss.* COMMON) }
    . = ALIGN(2);
    __code_end = %s;
    . = (__code_end - 1) / 0x1000 == . / 0x1000 ? ALIGN(0x1000) : ALIGN(4);
    __image_end = .;
    /DISCARD/ : { *(.comment) *(.note .note.*) *(.eh_frame*) }
}
""" % (res_size, ", ".join("%s %d" % (OVERLAYS[k][0], sizes[k]) for k in range(len(OVERLAYS))),
       res_text, res_tabs, table, DRUM_LMA, "\n".join(ovl),
       "\n".join("    __load_start_ovl_%s = LOADADDR(.ovl_%s);\n    __load_stop_ovl_%s = LOADADDR(.ovl_%s) + SIZEOF(.ovl_%s);"
                 % ((name,) * 5) for name, _ in OVERLAYS), code_end)
    tmp = out_path + ".tmp"
    open(tmp, "w").write(script)
    os.replace(tmp, out_path)


if __name__ == "__main__":
    main()
