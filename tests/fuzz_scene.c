/*
 * fuzz_scene.c -- libFuzzer target for the firmware's scene reader (make
 * fuzz; a short campaign in make test).  The fuzzer's bytes are the tape on
 * reader unit 0, read by scn_read (firmware/scene.c, lex.c, core.c, io.c,
 * fixed.c: the host build) through the reader device of tests/hw_double.c,
 * the hw.h double the unit tests use, in a core of the default 48 kW (4 kW
 * stack) -- or, when the input starts with the comment "#core N", N words.
 *
 * Invariants checked on every input (abort() is the finding):
 *  - the reader either returns, or halts with HW_HALT_SCENE (bad scene) or
 *    HW_HALT_CORE (core exhausted); any other halt is a firmware bug;
 *  - every console line it prints starts "fuzz.scn:LINE:COL: " with LINE
 *    within the input's lines and COL >= 1 (notes, warnings and the error
 *    alike),
 *    except the allocator's "core exhausted: ..." line on HW_HALT_CORE;
 *  - a bad scene prints exactly one error line, after any notes and
 *    warnings (a lamp within 2^-16 mm of a face's plane: scene.c); a scene
 *    read whole prints none;
 *  - a scene read whole leaves the allocator consistent (core_check), and
 *    every object it holds has at least 4 faces;
 *  - no sanitizer report (the target builds with ASan and UBSan).
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core.h"
#include "fw.h"
#include "hw.h"
#include "hw_double.h"
#include "scene.h"

#define FZ_CORE 49152u
#define FZ_STACK 4096u

static struct fw fz_fw;

static void fz_read(void *arg)
{
    (void)arg;
    memset(&fz_fw, 0, sizeof fz_fw);
    core_init(&fz_fw.core, hw_core(), hw_core_words(), hw_data_base());
    fz_fw.scene = scn_read(&fz_fw);
}

/* "#core N" at the very start: the core size for this input (so the
 * fuzzer reaches the exhaustion paths too). */
static uint32_t fz_core_words(const uint8_t *d, size_t n)
{
    static const char tag[] = "#core ";
    uint32_t w = 0;
    if (n < sizeof tag || memcmp(d, tag, sizeof tag - 1) != 0)
        return FZ_CORE;
    for (size_t i = sizeof tag - 1; i < n && d[i] >= '0' && d[i] <= '9' && w < 100000; i++)
        w = w * 10 + (uint32_t)(d[i] - '0');
    return w < FZ_STACK + 2 ? FZ_STACK + 2 : w > 65536 ? 65536 : w;
}

/* One console line: "fuzz.scn:LINE:COL: ..." with sane numbers. */
static int fz_line_ok(const char *s, const char *end, unsigned lines)
{
    static const char name[] = "fuzz.scn:";
    if ((size_t)(end - s) < sizeof name || memcmp(s, name, sizeof name - 1) != 0)
        return 0;
    s += sizeof name - 1;
    unsigned long line = 0, col = 0;
    const char *p = s;
    while (p < end && *p >= '0' && *p <= '9')
        line = line * 10 + (unsigned long)(*p++ - '0');
    if (p == s || p >= end || *p++ != ':')
        return 0;
    const char *q = p;
    while (p < end && *p >= '0' && *p <= '9')
        col = col * 10 + (unsigned long)(*p++ - '0');
    if (p == q || p + 1 >= end || p[0] != ':' || p[1] != ' ')
        return 0;
    return line >= 1 && line <= lines + 1 && col >= 1;
}

int LLVMFuzzerTestOneInput(const uint8_t *d, size_t n);
int LLVMFuzzerTestOneInput(const uint8_t *d, size_t n)
{
    unsigned lines = 1;
    for (size_t i = 0; i < n; i++)
        lines += d[i] == '\n';
    hwd_reset(fz_core_words(d, n), FZ_STACK);
    hwd_set_tape(0, "fuzz.scn", d, n);
    int rc = hwd_run(fz_read, NULL);
    if (rc != -1 && rc != HW_HALT_SCENE && rc != HW_HALT_CORE) {
        fprintf(stderr, "fuzz_scene: halt %d; console:\n%s\n", rc, hwd_console());
        abort();
    }
    const char *c = hwd_console();
    int errors = 0, exhausted = 0;
    for (const char *s = c; *s;) {
        const char *e = strchr(s, '\n');
        if (!e) {
            fprintf(stderr, "fuzz_scene: a console line without its end: %s\n", s);
            abort();
        }
        if (rc == HW_HALT_CORE && !strncmp(s, "core exhausted: ", 16)) {
            exhausted++;
        } else if (!fz_line_ok(s, e, lines)) {
            fprintf(stderr, "fuzz_scene: console line without FILE:LINE:COL: %.*s\n", (int)(e - s), s);
            abort();
        } else if (!strstr(s, ": note: ") && !strstr(s, ": warning: ")) {
            errors++;
            if (e[1]) {
                fprintf(stderr, "fuzz_scene: more after the error:\n%s\n", c);
                abort();
            }
        }
        s = e + 1;
    }
    if ((rc == HW_HALT_SCENE && errors != 1) || (rc == HW_HALT_CORE && exhausted != 1) ||
        (rc == -1 && errors != 0)) {
        fprintf(stderr, "fuzz_scene: halt %d with %d errors, %d exhaustions:\n%s\n", rc, errors,
                exhausted, c);
        abort();
    }
    if (rc == -1) {
        if (core_check(&fz_fw.core) != CORE_OK)
            abort();
        const struct scn_scene *sc = scn_get(&fz_fw);
        if (!sc || sc->nfaces < 4u * sc->nobjects)
            abort();
    }
    return 0;
}
