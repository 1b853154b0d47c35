/*
 * fwimage.c -- reads the 68020 firmware image (see fwimage.h).
 *
 * Invariants after a successful load: every segment lies inside the file;
 * core segments (paddr < FWI_DRUM_LMA) have paddr == vaddr and end at or
 * below image_end; drum segments lie in [FWI_DRUM_LMA, FWI_DRUM_LMA +
 * drum_bytes); every overlay lies in [ovl_base, ovl_end) when it runs.
 * The file is checked field by field before anything is trusted, so a
 * truncated or hostile file is a clear error, never a crash.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fwimage.h"

#define EM_68K 4
#define PT_LOAD 1
#define SHT_SYMTAB 2
#define STT_FUNC 2

static uint32_t be32(const uint8_t *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}
static uint16_t be16(const uint8_t *p)
{
    return (uint16_t)(p[0] << 8 | p[1]);
}

static int fwi_bad(struct fwi *f, char *why, size_t n, const char *msg)
{
    snprintf(why, n, "%s", msg);
    fwi_free(f);
    return -1;
}

static int fwi_cmp(const void *a, const void *b)
{
    const struct fwi_sym *x = a, *y = b;
    return x->addr < y->addr ? -1 : x->addr > y->addr;
}

static int fwi_ovl_cmp(const void *a, const void *b)
{
    const struct fwi_ovl *x = a, *y = b;
    return x->drum < y->drum ? -1 : x->drum > y->drum;
}

/* a NUL-terminated string at off inside [lo, hi) of the file, or NULL */
static const char *fwi_str(const struct fwi *f, uint32_t lo, uint32_t hi, uint32_t off)
{
    if (off >= hi - lo)
        return NULL;
    const char *s = (const char *)f->file + lo + off;
    if (!memchr(s, 0, hi - lo - off))
        return NULL;
    return s;
}

static int fwi_parse(struct fwi *f, char *why, size_t n)
{
    const uint8_t *d = f->file;
    if (f->len < 52 || memcmp(d, "\x7f" "ELF", 4) != 0)
        return fwi_bad(f, why, n, "not an ELF file");
    if (d[4] != 1 || d[5] != 2 || be16(d + 16) != 2 || be16(d + 18) != EM_68K)
        return fwi_bad(f, why, n, "not a 32-bit big-endian 68k executable");
    f->entry = be32(d + 24);
    uint32_t phoff = be32(d + 28), shoff = be32(d + 32);
    uint16_t phentsize = be16(d + 42), phnum = be16(d + 44);
    uint16_t shentsize = be16(d + 46), shnum = be16(d + 48), shstrndx = be16(d + 50);
    if (phnum == 0 || phentsize < 32 || phoff > f->len ||
        (uint64_t)phnum * phentsize > f->len - phoff)
        return fwi_bad(f, why, n, "program headers outside the file");
    if (shnum && (shentsize < 40 || shoff > f->len ||
                  (uint64_t)shnum * shentsize > f->len - shoff || shstrndx >= shnum))
        return fwi_bad(f, why, n, "section headers outside the file");
    f->seg = calloc(phnum, sizeof *f->seg);
    if (!f->seg)
        return fwi_bad(f, why, n, "out of memory");
    for (unsigned i = 0; i < phnum; i++) {
        const uint8_t *p = d + phoff + (size_t)i * phentsize;
        if (be32(p) != PT_LOAD || be32(p + 20) == 0)
            continue;
        struct fwi_seg *s = &f->seg[f->nseg++];
        uint32_t off = be32(p + 4);
        s->vaddr = be32(p + 8);
        s->paddr = be32(p + 12);
        s->filesz = be32(p + 16);
        s->memsz = be32(p + 20);
        if (off > f->len || s->filesz > f->len - off || s->filesz > s->memsz ||
            s->memsz > FWI_MAX_BYTES)
            return fwi_bad(f, why, n, "a segment lies outside the file");
        if (s->paddr < FWI_DRUM_LMA && s->paddr != s->vaddr)
            return fwi_bad(f, why, n, "a core segment's load and run addresses differ");
        if (s->paddr >= FWI_DRUM_LMA && s->paddr - FWI_DRUM_LMA > FWI_MAX_BYTES)
            return fwi_bad(f, why, n, "a drum segment lies beyond the drum");
        s->data = d + off;
    }
    if (f->nseg == 0)
        return fwi_bad(f, why, n, "no loadable segment");
    /* section names */
    const char *secname[256] = {0};
    if (shnum > 256)
        return fwi_bad(f, why, n, "too many sections");
    if (shnum) {
        const uint8_t *ss = d + shoff + (size_t)shstrndx * shentsize;
        uint32_t soff = be32(ss + 16), ssize = be32(ss + 20);
        if (soff > f->len || ssize > f->len - soff)
            return fwi_bad(f, why, n, "section names outside the file");
        for (unsigned i = 0; i < shnum; i++) {
            const uint8_t *sh = d + shoff + (size_t)i * shentsize;
            secname[i] = fwi_str(f, soff, soff + ssize, be32(sh));
            if (secname[i] && !strcmp(secname[i], ".text"))
                f->text_bytes = be32(sh + 20);
        }
    }
    /* symbols: the layout's, the overlays' extents, and every function */
    uint32_t have = 0;
    for (unsigned i = 0; i < shnum; i++) {
        const uint8_t *sh = d + shoff + (size_t)i * shentsize;
        if (be32(sh + 4) != SHT_SYMTAB)
            continue;
        uint32_t off = be32(sh + 16), size = be32(sh + 20), link = be32(sh + 24);
        if (link >= shnum || off > f->len || size > f->len - off)
            return fwi_bad(f, why, n, "symbol table outside the file");
        const uint8_t *st = d + shoff + (size_t)link * shentsize;
        uint32_t soff = be32(st + 16), ssize = be32(st + 20);
        if (soff > f->len || ssize > f->len - soff)
            return fwi_bad(f, why, n, "string table outside the file");
        unsigned cnt = size / 16;
        f->sym = calloc(cnt ? cnt : 1, sizeof *f->sym);
        if (!f->sym)
            return fwi_bad(f, why, n, "out of memory");
        for (int pass = 0; pass < 2; pass++) { /* pass 0: overlays; 1: the rest */
            if (pass == 1) /* overlay n is the n-th on the drum (HW_OV_*) */
                qsort(f->ovl, f->novl, sizeof f->ovl[0], fwi_ovl_cmp);
            for (unsigned k = 0; k < cnt; k++) {
                const uint8_t *e = d + off + 16 * (size_t)k;
                const char *name = fwi_str(f, soff, soff + ssize, be32(e));
                uint32_t val = be32(e + 4), sz = be32(e + 8);
                uint16_t shx = be16(e + 14);
                if (!name || !name[0])
                    continue;
                if (pass == 0) {
                    if (!strncmp(name, "__load_start_ovl_", 17)) {
                        if (f->novl >= FWI_MAX_OVERLAYS || val < FWI_DRUM_LMA)
                            return fwi_bad(f, why, n, "too many or misplaced overlays");
                        unsigned o = f->novl++;
                        snprintf(f->ovl[o].name, sizeof f->ovl[o].name, "%s", name + 17);
                        f->ovl[o].drum = val - FWI_DRUM_LMA;
                    }
                    continue;
                }
                if (!strcmp(name, "__image_end")) { f->image_end = val; have |= 1; }
                else if (!strcmp(name, "__ovl_base")) f->ovl_base = val;
                else if (!strcmp(name, "__ovl_end")) f->ovl_end = val;
                for (unsigned o = 0; o < f->novl; o++) {
                    char want[48];
                    snprintf(want, sizeof want, "__load_stop_ovl_%s", f->ovl[o].name);
                    if (!strcmp(name, want))
                        f->ovl[o].bytes = val - FWI_DRUM_LMA - f->ovl[o].drum;
                    snprintf(want, sizeof want, "__ovl_%s_text_end", f->ovl[o].name);
                    if (!strcmp(name, want))
                        f->ovl[o].text_bytes = val - f->ovl_base;
                }
                if ((e[12] & 0xF) == STT_FUNC && val < FWI_DRUM_LMA) {
                    struct fwi_sym *y = &f->sym[f->nsym++];
                    y->addr = val;
                    y->size = sz;
                    y->name = name;
                    y->ovl = -1;
                    const char *sn = shx < shnum ? secname[shx] : NULL;
                    for (unsigned o = 0; sn && o < f->novl; o++)
                        if (!strncmp(sn, ".ovl_", 5) && !strcmp(sn + 5, f->ovl[o].name))
                            y->ovl = (int)o;
                }
            }
        }
        break;
    }
    if ((have & 1) == 0)
        return fwi_bad(f, why, n, "no __image_end symbol (not a senko firmware image)");
    qsort(f->sym, f->nsym, sizeof *f->sym, fwi_cmp);
    /* the layout holds together */
    for (unsigned i = 0; i < f->nseg; i++) {
        const struct fwi_seg *s = &f->seg[i];
        if (s->paddr < FWI_DRUM_LMA) {
            if ((uint64_t)s->vaddr + s->memsz > f->image_end)
                return fwi_bad(f, why, n, "a core segment lies beyond __image_end");
        } else {
            uint32_t end = s->paddr - FWI_DRUM_LMA + s->memsz;
            if (end > f->drum_bytes)
                f->drum_bytes = end;
            if (f->novl == 0 || s->vaddr < f->ovl_base || (uint64_t)s->vaddr + s->memsz > f->ovl_end)
                return fwi_bad(f, why, n, "a drum segment does not run inside the overlay region");
        }
    }
    for (unsigned o = 0; o < f->novl; o++)
        if ((uint64_t)f->ovl[o].drum + f->ovl[o].bytes > f->drum_bytes ||
            f->ovl[o].bytes > f->ovl_end - f->ovl_base)
            return fwi_bad(f, why, n, "an overlay's extent is inconsistent");
    if (f->entry >= f->image_end || (f->entry & 1))
        return fwi_bad(f, why, n, "the entry point is not in the image");
    return 0;
}

int fwi_load_mem(struct fwi *f, const void *data, size_t len, char *why, size_t whylen)
{
    memset(f, 0, sizeof *f);
    if (len > FWI_MAX_BYTES)
        return fwi_bad(f, why, whylen, "larger than 16 MiB: not a firmware image");
    f->file = malloc(len ? len : 1);
    if (!f->file)
        return fwi_bad(f, why, whylen, "out of memory");
    memcpy(f->file, data, len);
    f->len = len;
    return fwi_parse(f, why, whylen);
}

int fwi_load_file(struct fwi *f, const char *path, char *why, size_t whylen)
{
    FILE *fp = fopen(path, "rb");
    memset(f, 0, sizeof *f);
    if (!fp) {
        snprintf(why, whylen, "%s", strerror(errno));
        return -1;
    }
    size_t cap = 1 << 16, len = 0;
    uint8_t *buf = malloc(cap);
    while (buf) {
        size_t got = fread(buf + len, 1, cap - len, fp);
        len += got;
        if (got == 0)
            break;
        if (len == cap) {
            if (cap > FWI_MAX_BYTES)
                break;
            uint8_t *nb = realloc(buf, cap * 2);
            if (!nb) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = nb;
            cap *= 2;
        }
    }
    int err = ferror(fp);
    fclose(fp);
    if (!buf) {
        snprintf(why, whylen, "out of memory");
        return -1;
    }
    if (err) {
        free(buf);
        snprintf(why, whylen, "read error");
        return -1;
    }
    int rc = fwi_load_mem(f, buf, len, why, whylen);
    free(buf);
    return rc;
}

void fwi_free(struct fwi *f)
{
    free(f->file);
    free(f->seg);
    free(f->sym);
    memset(f, 0, sizeof *f);
}

const struct fwi_sym *fwi_sym_at(const struct fwi *f, uint32_t a, int ovl)
{
    unsigned lo = 0, hi = f->nsym;
    while (lo < hi) { /* first symbol with addr > a */
        unsigned mid = (lo + hi) / 2;
        if (f->sym[mid].addr <= a)
            lo = mid + 1;
        else
            hi = mid;
    }
    while (lo > 0) { /* overlays share addresses: the one in core */
        const struct fwi_sym *s = &f->sym[--lo];
        if (s->ovl >= 0 && s->ovl != ovl)
            continue;
        return a < s->addr + (s->size ? s->size : 1) ? s : NULL;
    }
    return NULL;
}

void fwi_where(const struct fwi *f, uint32_t a, int ovl, char *buf, size_t n)
{
    const struct fwi_sym *s = f ? fwi_sym_at(f, a, ovl) : NULL;
    if (s)
        snprintf(buf, n, "0x%08X (%s+0x%X)", a, s->name, a - s->addr);
    else
        snprintf(buf, n, "0x%08X", a);
}
