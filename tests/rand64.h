/*
 * rand64.h -- the tests' random 64-bit patterns (xorshift64): rnd() plain,
 * rnd64() with a random bit length, sign and shape, so that edges like
 * 2^k, 2^k - 1 and all-ones come up often.  A test defines RAND64_SEED
 * before including it (each its own sequence).
 */
#ifndef SENKO_TESTS_RAND64_H
#define SENKO_TESTS_RAND64_H
#include <stdint.h>

static uint64_t rng_s = RAND64_SEED;
static inline uint64_t rnd(void)
{
    rng_s ^= rng_s << 13;
    rng_s ^= rng_s >> 7;
    rng_s ^= rng_s << 17;
    return rng_s;
}
static inline uint64_t rnd64(void)
{
    uint64_t v = rnd();
    switch (rnd() % 8) {
    case 0: return (uint64_t)1 << (rnd() % 64);
    case 1: return ((uint64_t)1 << (rnd() % 64)) - 1;
    case 2: return ~(uint64_t)0 << (rnd() % 64);
    case 3: return v >> (rnd() % 64);
    case 4: return (uint64_t)0 - (v >> (rnd() % 64));
    default: return v;
    }
}
#endif
