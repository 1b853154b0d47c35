/*
 * mem68k.c -- memcpy and memset for the 68020 image.  A freestanding C
 * compiler may call these for struct copies and initialisations (gcc does
 * at -Os on m68k, for copies of 12 bytes and more; on x86-64 at -O3 it
 * inlines them), so the board layer provides them, in the firmware's own
 * words.  Not libc: only these two.  The copies it is asked for are small
 * structs, word-aligned (the 68k ABI aligns every struct to 2), so the
 * common path moves longs; the 68020 takes a long at any even address.
 * Built with -fno-tree-loop-distribute-patterns, so the loops stay loops.
 */
#include <stddef.h>
#include <stdint.h>

void *memcpy(void *dst, const void *src, size_t n);
void *memset(void *dst, int c, size_t n);

void *memcpy(void *dst, const void *src, size_t n)
{
    uint8_t *d = dst;
    const uint8_t *s = src;
    if ((((uintptr_t)d | (uintptr_t)s) & 1) == 0) {
        uint32_t *dl = (uint32_t *)(void *)d;
        const uint32_t *sl = (const uint32_t *)(const void *)s;
        for (size_t k = n >> 2; k; k--)
            *dl++ = *sl++;
        d = (uint8_t *)dl;
        s = (const uint8_t *)sl;
        n &= 3;
    }
    while (n--)
        *d++ = *s++;
    return dst;
}

void *memset(void *dst, int c, size_t n)
{
    uint8_t *d = dst;
    while (n--)
        *d++ = (uint8_t)c;
    return dst;
}
