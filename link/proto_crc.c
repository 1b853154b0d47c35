/*
 * proto_crc.c -- FCS-32 and FCS-16 of RFC 1662 (reflected polynomials
 * 0xEDB88320 and 0x8408, initial value all ones), table driven; FCS-32
 * eight bytes a step ("slicing by 8": the frame checksum runs over 786,432
 * bytes at every frame end, on both sides), bytes read one by one, so
 * nothing depends on the machine's byte order or alignment.
 * Invariant: proto_fcsNN(INIT, data || ~fcs as sent LSB first) == GOOD.
 * The tables are built once (pthread_once), so any thread may call these.
 */
#include <pthread.h>

#include "proto.h"

static uint32_t crc_tab32[8][256]; /* [k][i]: i followed by k zero bytes */
static uint16_t crc_tab16[256];
static pthread_once_t crc_once = PTHREAD_ONCE_INIT;

static void crc_build(void)
{
    for (uint32_t i = 0; i < 256; i++) {
        uint32_t c = i;
        uint16_t d = (uint16_t)i;
        for (int k = 0; k < 8; k++) {
            c = (c & 1) ? (c >> 1) ^ 0xEDB88320u : c >> 1;
            d = (uint16_t)((d & 1) ? (d >> 1) ^ 0x8408u : d >> 1);
        }
        crc_tab32[0][i] = c;
        crc_tab16[i] = d;
    }
    for (int k = 1; k < 8; k++)
        for (uint32_t i = 0; i < 256; i++)
            crc_tab32[k][i] = (crc_tab32[k - 1][i] >> 8) ^ crc_tab32[0][crc_tab32[k - 1][i] & 0xFF];
}

uint32_t proto_fcs32(uint32_t fcs, const void *p, size_t n)
{
    const uint8_t *b = p;
    pthread_once(&crc_once, crc_build);
    const uint32_t (*t)[256] = crc_tab32;
    for (; n >= 8; n -= 8, b += 8) {
        uint32_t lo = fcs ^ ((uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 |
                             (uint32_t)b[3] << 24);
        fcs = t[7][lo & 0xFF] ^ t[6][lo >> 8 & 0xFF] ^ t[5][lo >> 16 & 0xFF] ^ t[4][lo >> 24] ^
              t[3][b[4]] ^ t[2][b[5]] ^ t[1][b[6]] ^ t[0][b[7]];
    }
    while (n--)
        fcs = (fcs >> 8) ^ t[0][(fcs ^ *b++) & 0xFF];
    return fcs;
}

uint16_t proto_fcs16(uint16_t fcs, const void *p, size_t n)
{
    const uint8_t *b = p;
    pthread_once(&crc_once, crc_build);
    while (n--)
        fcs = (uint16_t)((fcs >> 8) ^ crc_tab16[(fcs ^ *b++) & 0xFF]);
    return fcs;
}

uint32_t proto_crc32(const void *p, size_t n)
{
    return ~proto_fcs32(PROTO_FCS32_INIT, p, n);
}
