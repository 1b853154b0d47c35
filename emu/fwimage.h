/*
 * fwimage.h -- the 68020 firmware image (build/senko-fw.elf), as the
 * machine loads it: an ELF32 big-endian m68k executable whose program
 * headers say what goes into core (load address = run address, below
 * FWI_DRUM_LMA) and what goes onto the drum (the overlays, load addresses
 * from FWI_DRUM_LMA up), and whose symbols name the layout
 * (__image_end, __ovl_base, __ovl_end; docs/machine.md "The image").
 *
 * Who calls what: cpu_m68k.c loads the image once per machine
 * (fwi_load_file or fwi_load_mem), copies the core segments and the drum,
 * and names PCs by function (fwi_sym_at) in fault messages and profiles.
 */
#ifndef SENKO_FWIMAGE_H
#define SENKO_FWIMAGE_H

#include <stddef.h>
#include <stdint.h>

#define FWI_DRUM_LMA 0x10000000u /* tools/fw_overlays.py's DRUM_LMA */
#define FWI_MAX_BYTES (16u << 20)
#define FWI_MAX_OVERLAYS 8

struct fwi_seg {
    uint32_t vaddr, paddr, filesz, memsz;
    const uint8_t *data;          /* filesz bytes inside the file */
};

struct fwi_sym {
    uint32_t addr, size;
    const char *name;             /* inside the file's string table */
    int ovl;                      /* overlay it belongs to, -1 resident */
};

struct fwi_ovl {
    char name[16];                /* "read", "pass1", ... */
    uint32_t drum, bytes;         /* drum byte offset, length */
    uint32_t text_bytes;          /* of which code (up to __ovl_NAME_text_end) */
};

struct fwi {
    uint8_t *file;                /* the whole file (owned) */
    size_t len;
    uint32_t entry;
    struct fwi_seg *seg;
    unsigned nseg;
    struct fwi_sym *sym;          /* functions, sorted by address */
    unsigned nsym;
    /* the layout (byte addresses in core) */
    uint32_t image_end;           /* __image_end: vectors to bss */
    uint32_t ovl_base, ovl_end;   /* the overlay region (0, 0 without one) */
    uint32_t text_bytes;          /* resident code (.text) */
    uint32_t drum_bytes;          /* all overlays, as stored on the drum */
    unsigned novl;                /* overlays: the .ovl_* sections */
    struct fwi_ovl ovl[FWI_MAX_OVERLAYS]; /* in drum order: overlay n is HW_OV n */
};

/* Read and check an image.  Returns 0, or -1 with a one-line reason in why
 * ("not an ELF file", "not a 68k executable", "segment outside ...").  */
int fwi_load_file(struct fwi *f, const char *path, char *why, size_t whylen);
/* The same from bytes in memory (copied). */
int fwi_load_mem(struct fwi *f, const void *data, size_t len, char *why, size_t whylen);
void fwi_free(struct fwi *f);

/* The function containing byte address a while overlay ovl (-1: none) is
 * in core, or NULL. */
const struct fwi_sym *fwi_sym_at(const struct fwi *f, uint32_t a, int ovl);
/* "0x0000b9e2 (fn+0x2)" for a, or "0x0000b9e2" when no function holds it. */
void fwi_where(const struct fwi *f, uint32_t a, int ovl, char *buf, size_t n);

#endif
