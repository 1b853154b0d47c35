/*
 * senko-emu.c -- the machine's front end: `senko-emu SCENE [options]`
 * (the SPEC's command-line contract).  Parses the options, builds the
 * machine (core, tapes on the reader, switches on the front panel), opens
 * the serial line when asked, runs the firmware, then writes what was asked
 * for: the final frame memory (-o), the measurements (--stats).
 *
 * Invariants: standard output carries only results (the printer, and
 * --stats -); everything else goes to standard error.  A picture file
 * appears only after a successful run, whole (written to a temporary name
 * beside it, then renamed).  Exit codes: 0 done, 1 usage, 2 bad scene (or a
 * scene / probe file that cannot be read), 3 core exhausted or machine
 * fault, 4 link failure.
 */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "hw.h"
#include "img.h"
#include "link.h"
#include "machine.h"
#include "xport_spec.h"

#define EMU_VERSION "senko-emu 1.0 (senko 1; machine: OKITAC System 50/40 + Graphica M508R, reconstructed)"

struct emu_opts {
    const char *scene, *out, *stats, *probe;
    double out_ms, out_cpu_ms; /* writing -o: wall and CPU time (for --stats) */
    int paper, no_shadows, per_pixel, regs;
    unsigned long core_words, stack_words, max_events;
    struct serial_cfg ser;
};

static void emu_usage(FILE *f)
{
    fprintf(f,
"usage: senko-emu SCENE [options]\n"
"Run the senko firmware on the emulated machine and render SCENE.\n"
"\n"
"  -o FILE.png|.ppm     write the final frame memory to FILE\n"
"  --stats FILE         write the run's measurements as JSON (- for stdout)\n"
"  --probe FILE         lux-meter mode: FILE has lines \"x y z nx ny nz\"; print\n"
"                       the direct illuminance E (lux) at each, one per line\n"
"  --shading exact|paper  exact closed form (default) or the paper's method\n"
"  --core-words N       core size in 16-bit words (default %u, at most %u)\n"
"  --stack-words N      words of core reserved for the stack (default %u)\n"
"  --link SPEC          serve frames over a link: stdio, pty, tcp:ADDR:PORT,\n"
"                       unix:PATH, tty:PATH[@BAUD]\n"
"  --baud N             emulated line speed (default: unthrottled)\n"
"  --line-noise ber=R[,drop=R][,seed=N]   emulated line noise\n"
"  --link-timeout S     after the run, wait at most S seconds for a host\n"
"                       to attach (default 60; 0 = for ever)\n"
"  --max-events N       stop the machine (fault, exit 3) after N port accesses\n"
"  --regs               print every device register at halt (stderr)\n"
"  --help, --version\n"
"\n"
"Exit codes: 0 done, 1 usage, 2 bad scene, 3 core exhausted or machine fault,\n"
"4 link failure.\n",
            MACH_CORE_DEFAULT, MACH_CORE_MAX, MACH_STACK_DEFAULT);
}

static int emu_bad(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int emu_bad(const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "senko-emu: ");
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\nTry 'senko-emu --help'.\n");
    return 1;
}

/* A decimal number in [lo, hi], nothing else. */
static int emu_number(const char *opt, const char *s, unsigned long lo, unsigned long hi,
                      unsigned long *v)
{
    char *end;
    unsigned long n;
    if (s[0] == '-' && s[1] >= '0' && s[1] <= '9' && strspn(s + 1, "0123456789") == strlen(s + 1))
        return emu_bad("%s %s: must be %lu to %lu", opt, s, lo, hi); /* a number, negative */
    if (s[0] < '0' || s[0] > '9')
        return emu_bad("%s %s: not a number", opt, s);
    errno = 0;
    n = strtoul(s, &end, 10);
    if (errno || *end)
        return emu_bad("%s %s: not a number", opt, s);
    if (n < lo || n > hi)
        return emu_bad("%s %s: must be %lu to %lu", opt, s, lo, hi);
    *v = n;
    return 0;
}

static int emu_parse(int argc, char **argv, struct emu_opts *o)
{
    int i;
    memset(o, 0, sizeof *o);
    o->ser.timeout_s = -1;
    o->core_words = MACH_CORE_DEFAULT;
    o->stack_words = MACH_STACK_DEFAULT;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i], *val = NULL, *eq;
        char name[32];
        int takes;
        if (a[0] != '-' || strcmp(a, "-") == 0) {
            if (o->scene)
                return emu_bad("one scene at a time (%s and %s)", o->scene, a);
            o->scene = a;
            continue;
        }
        if (strcmp(a, "--") == 0) {
            if (i + 1 < argc && !o->scene && i + 2 == argc) {
                o->scene = argv[i + 1];
                break;
            }
            return emu_bad("%s: expected one scene after it", a);
        }
        /* --name=value or --name value */
        eq = strncmp(a, "--", 2) == 0 ? strchr(a, '=') : NULL;
        snprintf(name, sizeof name, "%.*s", eq ? (int)(eq - a) : (int)strlen(a), a);
        if (eq && (!strcmp(name, "--help") || !strcmp(name, "--version") ||
                   !strcmp(name, "--no-shadows") || !strcmp(name, "--per-pixel") ||
                   !strcmp(name, "--regs")))
            return emu_bad("%s: takes no value", name);
        if (!strcmp(name, "--help") || !strcmp(name, "-h")) {
            emu_usage(stdout);
            exit(0);
        }
        if (!strcmp(name, "--version")) {
            printf("%s\n", EMU_VERSION);
            exit(0);
        }
        takes = !strcmp(name, "-o") || !strcmp(name, "--stats") || !strcmp(name, "--probe") ||
                !strcmp(name, "--shading") || !strcmp(name, "--core-words") ||
                !strcmp(name, "--stack-words") || !strcmp(name, "--link") ||
                !strcmp(name, "--baud") || !strcmp(name, "--line-noise") ||
                !strcmp(name, "--link-timeout") ||
                !strcmp(name, "--output") || !strcmp(name, "--max-events");
        if (takes) {
            if (eq)
                val = eq + 1;
            else if (i + 1 < argc)
                val = argv[++i];
            else
                return emu_bad("%s: needs a value", name);
            if (!*val)
                return emu_bad("%s: needs a value", name);
        } else if (eq) {
            return emu_bad("%s: takes no value", name);
        }
        if (!strcmp(name, "-o") || !strcmp(name, "--output")) {
            if (img_kind_of(val) == IMG_NONE)
                return emu_bad("-o %s: the file name must end in .png or .ppm", val);
            o->out = val;
        } else if (!strcmp(name, "--stats")) {
            o->stats = val;
        } else if (!strcmp(name, "--probe")) {
            o->probe = val;
        } else if (!strcmp(name, "--shading")) {
            if (!strcmp(val, "exact"))
                o->paper = 0;
            else if (!strcmp(val, "paper"))
                o->paper = 1;
            else
                return emu_bad("--shading %s: must be exact or paper", val);
        } else if (!strcmp(name, "--core-words")) {
            if (emu_number(name, val, MACH_CORE_MIN, MACH_CORE_MAX, &o->core_words))
                return 1;
        } else if (!strcmp(name, "--stack-words")) {
            if (emu_number(name, val, MACH_STACK_MIN, MACH_STACK_MAX, &o->stack_words))
                return 1;
        } else if (!strcmp(name, "--max-events")) {
            if (emu_number(name, val, 1, (unsigned long)-1, &o->max_events))
                return 1;
        } else if (!strcmp(name, "--link")) {
            struct xps spec;
            char err[400];
            if (xps_parse(val, XPS_SERVE, &spec, err, sizeof err) != 0)
                return emu_bad("%s", err);
            o->ser.spec = val;
        } else if (!strcmp(name, "--baud")) {
            unsigned long b;
            if (emu_number(name, val, 1, 100000000ul, &b))
                return 1;
            o->ser.baud = (long)b;
        } else if (!strcmp(name, "--link-timeout")) {
            unsigned long t;
            if (emu_number(name, val, 0, 86400ul, &t))
                return 1;
            o->ser.timeout_s = (long)t;
        } else if (!strcmp(name, "--line-noise")) {
            if (serial_parse_noise(val, &o->ser) != 0) {
                fprintf(stderr, "Try 'senko-emu --help'.\n");
                return 1;
            }
            o->ser.noise = 1;
        } else if (!strcmp(name, "--no-shadows")) {
            o->no_shadows = 1; /* hidden diagnostic: unshadowed illuminance */
        } else if (!strcmp(name, "--per-pixel")) {
            o->per_pixel = 1; /* hidden diagnostic: no pass-2 span interpolation */
        } else if (!strcmp(name, "--regs")) {
            o->regs = 1;
        } else {
            return emu_bad("unknown option %s", a);
        }
    }
    if (!o->scene)
        return emu_bad("no scene file given");
    if (o->ser.spec && strcmp(o->ser.spec, "stdio") == 0 && o->stats &&
        strcmp(o->stats, "-") == 0)
        return emu_bad("--stats -: standard output is the link (--link stdio)");
    if (o->stats && o->out && strcmp(o->stats, o->out) == 0)
        return emu_bad("--stats and -o name the same file %s", o->out);
    return 0;
}

/* --- output files: temporary name, then rename ---------------------------------- */

static int emu_write_picture(const struct machine *m, const char *path)
{
    char tmp[4096];
    int (*wr)(const char *, int, int, const uint8_t *, size_t) =
        img_kind_of(path) == IMG_PPM ? img_write_ppm : img_write_png;
    if (img_temp_name(path, tmp, sizeof tmp) != 0) {
        fprintf(stderr, "senko-emu: cannot write %s: name too long\n", path);
        return -1;
    }
    if (wr(tmp, HW_DSP_WIDTH, HW_DSP_HEIGHT, dsp_frame(m), DSP_STRIDE) != 0) {
        fprintf(stderr, "senko-emu: cannot write %s: %s\n", path, img_error());
        img_discard(tmp, path);
        return -1;
    }
    if (img_commit(tmp, path) != 0) {
        fprintf(stderr, "senko-emu: cannot write %s: %s\n", path, strerror(errno));
        img_discard(tmp, path);
        return -1;
    }
    return 0;
}

static double emu_ms(uint64_t ns)
{
    return (double)ns / 1e6;
}

/* CPU time of the process, ns (for output_cpu_ms: a loaded host stretches
 * wall time, not this) */
static uint64_t emu_cpu_ns(void)
{
    struct timespec ts;
    if (clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts) != 0)
        return 0;
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

static uint32_t emu_measure(const struct machine *m, unsigned key)
{
    return (m->pnl.measured & (1u << key)) ? m->pnl.measure[key] : 0;
}

static void emu_json(FILE *f, const struct machine *m, const struct emu_opts *o, int rc)
{
    static const char *const phase[HW_PH_COUNT] = {"boot", "read", "prepare", "pass1",
                                                   "pass2", "probe", "done"};
    const struct pnl_state *p = &m->pnl;
    unsigned k;
    fprintf(f, "{\n");
    fprintf(f, "  \"scene\": \"");
    for (const char *s = o->scene; *s; s++) {
        if (*s == '"' || *s == '\\')
            fputc('\\', f);
        if ((unsigned char)*s >= 0x20)
            fputc(*s, f);
    }
    fprintf(f, "\",\n");
    fprintf(f, "  \"exit_code\": %d,\n", rc);
    fprintf(f, "  \"halt_code\": %d,\n", m->halt_code);
    fprintf(f, "  \"fault\": \"");
    for (const char *s = m->fault_msg; *s; s++) {
        if (*s == '"' || *s == '\\')
            fputc('\\', f);
        if ((unsigned char)*s >= 0x20)
            fputc(*s, f);
    }
    fprintf(f, "\",\n");
    fprintf(f, "  \"shading\": \"%s\",\n", o->paper ? "paper" : "exact");
    fprintf(f, "  \"probe\": %s,\n", o->probe ? "true" : "false");
    fprintf(f, "  \"core_words_limit\": %u,\n", m->cfg.core_words);
    fprintf(f, "  \"core_words_peak\": %u,\n", mach_core_peak(m));
    fprintf(f, "  \"stack_words_limit\": %u,\n", m->cfg.stack_words);
    fprintf(f, "  \"stack_words_peak\": %u,\n", m->stack_peak);
    fprintf(f, "  \"heap_words_limit\": %u,\n", m->cfg.core_words - m->cfg.stack_words);
    fprintf(f, "  \"heap_words_peak\": %u,\n", mach_heap_peak(m));
    fprintf(f, "  \"heap_words_touched\": %u,\n", m->heap_touched);
    /* a run that ran out of core: the request that did not fit */
    fprintf(f, "  \"core_need_words\": %u,\n", emu_measure(m, HW_MK_CORE_NEED));
    fprintf(f, "  \"core_free_words\": %u,\n", emu_measure(m, HW_MK_CORE_FREE));
    fprintf(f, "  \"core_scene_words\": %u,\n", emu_measure(m, HW_MK_CORE_SCENE));
    fprintf(f, "  \"core_lamp_words\": %u,\n", emu_measure(m, HW_MK_CORE_LAMP));
    fprintf(f, "  \"core_frame_words\": %u,\n", emu_measure(m, HW_MK_CORE_FRAME));
    fprintf(f, "  \"core_line_words\": %u,\n", emu_measure(m, HW_MK_CORE_LINE));
    fprintf(f, "  \"core_poly_words\": %u,\n", emu_measure(m, HW_MK_CORE_POLY));
    fprintf(f, "  \"core_loops_words\": %u,\n", emu_measure(m, HW_MK_CORE_LOOPS));
    fprintf(f, "  \"render_ms\": %.3f,\n", emu_ms(m->run_ns));
    fprintf(f, "  \"read_ms\": %.3f,\n", emu_ms(p->phase_ns[HW_PH_READ]));
    fprintf(f, "  \"prepare_ms\": %.3f,\n", emu_ms(p->phase_ns[HW_PH_PREPARE]));
    fprintf(f, "  \"pass1_ms\": %.3f,\n", emu_ms(p->phase_ns[HW_PH_PASS1]));
    fprintf(f, "  \"pass2_ms\": %.3f,\n", emu_ms(p->phase_ns[HW_PH_PASS2]));
    fprintf(f, "  \"probe_ms\": %.3f,\n", emu_ms(p->phase_ns[HW_PH_PROBE]));
    fprintf(f, "  \"output_ms\": %.3f,\n", o->out_ms);
    fprintf(f, "  \"output_cpu_ms\": %.3f,\n", o->out_cpu_ms);
    fprintf(f, "  \"objects\": %u,\n", emu_measure(m, HW_MK_OBJECTS));
    fprintf(f, "  \"faces\": %u,\n", emu_measure(m, HW_MK_FACES));
    fprintf(f, "  \"lamps\": %u,\n", emu_measure(m, HW_MK_LAMPS));
    fprintf(f, "  \"pixels_lit\": %u,\n", emu_measure(m, HW_MK_PIXELS_LIT));
    fprintf(f, "  \"pixels_penumbra\": %u,\n", emu_measure(m, HW_MK_PIXELS_PENUMBRA));
    fprintf(f, "  \"pixels_umbra\": %u,\n", emu_measure(m, HW_MK_PIXELS_UMBRA));
    fprintf(f, "  \"fb_reads\": %llu,\n", (unsigned long long)m->dsp.reads);
    fprintf(f, "  \"fb_writes\": %llu,\n", (unsigned long long)m->dsp.writes);
    fprintf(f, "  \"fb_erases\": %llu,\n", (unsigned long long)m->dsp.erases);
    fprintf(f, "  \"fb_out_of_range\": %llu,\n", (unsigned long long)m->dsp.range_errors);
    fprintf(f, "  \"frames\": %u,\n", m->dsp.frame);
    fprintf(f, "  \"events\": %llu,\n", (unsigned long long)m->clk.events);
    fprintf(f, "  \"phase_events\": {");
    for (k = 0; k < HW_PH_COUNT; k++)
        fprintf(f, "%s\"%s\": %llu", k ? ", " : "", phase[k],
                (unsigned long long)p->phase_events[k]);
    fprintf(f, "},\n");
    fprintf(f, "  \"phase_ms\": {");
    for (k = 0; k < HW_PH_COUNT; k++)
        fprintf(f, "%s\"%s\": %.3f", k ? ", " : "", phase[k], emu_ms(p->phase_ns[k]));
    fprintf(f, "},\n");
    fprintf(f, "  \"measurements\": {");
    for (k = 1; k < HW_MK_COUNT; k++)
        if (p->measured & (1u << k))
            fprintf(f, "%s\"%u\": %u", (p->measured & ((1u << k) - 1)) ? ", " : "", k,
                    p->measure[k]);
    fprintf(f, "},\n");
    fprintf(f, "  \"reader_bytes\": %llu,\n", (unsigned long long)m->rdr.bytes);
    fprintf(f, "  \"console_chars\": %llu,\n", (unsigned long long)m->con.chars);
    fprintf(f, "  \"printer_chars\": %llu\n", (unsigned long long)m->lpt.chars);
    fprintf(f, "}\n");
}

static int emu_write_stats(const struct machine *m, const struct emu_opts *o, int rc)
{
    char tmp[4096];
    FILE *f;
    if (strcmp(o->stats, "-") == 0) {
        emu_json(stdout, m, o, rc);
        return fflush(stdout) == 0 ? 0 : -1;
    }
    if (img_temp_name(o->stats, tmp, sizeof tmp) != 0 || !(f = fopen(tmp, "w"))) {
        fprintf(stderr, "senko-emu: cannot write %s: %s\n", o->stats, strerror(errno));
        return -1;
    }
    emu_json(f, m, o, rc);
    if (ferror(f) | (fclose(f) != 0) || img_commit(tmp, o->stats) != 0) {
        fprintf(stderr, "senko-emu: cannot write %s: %s\n", o->stats, strerror(errno));
        img_discard(tmp, o->stats);
        return -1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    struct emu_opts o;
    struct mach_cfg cfg;
    struct machine *m;
    char why[512];
    int rc, link_rc = 0;

    if (emu_parse(argc, argv, &o) != 0)
        return 1;

    mach_cfg_default(&cfg);
    cfg.entry = fw_main;
    cfg.core_words = (uint32_t)o.core_words;
    cfg.stack_words = (uint32_t)o.stack_words;
    cfg.max_events = o.max_events;
    cfg.switches = (uint16_t)((o.paper ? HW_SW_SHADING_PAPER : 0) |
                              (o.probe ? HW_SW_PROBE : 0) |
                              (o.no_shadows ? HW_SW_NO_SHADOWS : 0) |
                              (o.per_pixel ? HW_SW_PER_PIXEL : 0));
    cfg.tape[0] = o.scene;
    cfg.tape[1] = o.probe;
    /* --link stdio: standard output is the line, so the printer goes to
     * standard error rather than into the frame stream */
    if (o.ser.spec && strcmp(o.ser.spec, "stdio") == 0)
        cfg.printer = stderr;
    rc = mach_create(&m, &cfg, why, sizeof why);
    if (rc != MACH_EXIT_OK) {
        fprintf(stderr, "senko-emu: %s\n", why);
        return rc;
    }
    if (o.ser.spec && serial_open(m, &o.ser) != 0) {
        mach_destroy(m);
        return 4;
    }

    rc = mach_run(m);
    if (m->fault != MACH_FAULT_NONE)
        fprintf(stderr, "senko-emu: %s\n", mach_fault_msg(m));
    if (o.regs)
        mach_dump_regs(m, stderr);
    if (rc == MACH_EXIT_OK && o.out) {
        uint64_t t0 = mach_now_ns(), c0 = emu_cpu_ns();
        if (emu_write_picture(m, o.out) != 0)
            rc = MACH_EXIT_USAGE; /* the file named by -o cannot be written */
        o.out_ms = emu_ms(mach_now_ns() - t0);
        o.out_cpu_ms = emu_ms(emu_cpu_ns() - c0);
    }
    if (o.stats && emu_write_stats(m, &o, rc) != 0 && rc == MACH_EXIT_OK)
        rc = MACH_EXIT_USAGE;
    link_rc = mach_finish(m);
    mach_destroy(m);
    if (rc == MACH_EXIT_OK && link_rc != 0)
        rc = link_rc;
    return rc;
}
