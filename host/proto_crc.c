/*
 * proto_crc.c -- FCS-32 and FCS-16 of RFC 1662 (reflected polynomials
 * 0xEDB88320 and 0x8408, initial value all ones), table driven.
 * Invariant: proto_fcsNN(INIT, data || ~fcs as sent LSB first) == GOOD.
 * The tables are built once (pthread_once), so any thread may call these.
 */
#include <pthread.h>

#include "proto.h"

static uint32_t crc_tab32[256];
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
        crc_tab32[i] = c;
        crc_tab16[i] = d;
    }
}

uint32_t proto_fcs32(uint32_t fcs, const void *p, size_t n)
{
    const uint8_t *b = p;
    pthread_once(&crc_once, crc_build);
    while (n--)
        fcs = (fcs >> 8) ^ crc_tab32[(fcs ^ *b++) & 0xFF];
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
