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
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "dev_display.h"
#include "dev_serial.h"
#include "hw.h"
#include "img.h"
#include "machine.h"
#include "xport_spec.h"

/* the 68020's default stack: its measured need (docs/machine.md) and room
 * to grow; the host's is MACH_STACK_DEFAULT */
#define EMU_STACK_M68020 2048u
#define EMU_VERSION "senko-emu 1.0 (senko 1; machine: OKITAC System 50/40 + Graphica M508R, reconstructed)"

struct emu_opts {
    const char *scene, *out, *stats, *probe, *image, *profile, *grid_spec;
    double out_ms, out_cpu_ms; /* writing -o: wall and CPU time (for --stats) */
    int paper, no_shadows, per_pixel, regs, cpu, stack_set;
    int grid, falsecolor, view_given, scale_given, contours_given;
    int32_t grid_mm[6];          /* x0 y0 x1 y1 z step, millimetres */
    uint32_t scale_q16, contours;
    unsigned long core_words, stack_words, max_events, max_insns;
    struct serial_cfg ser;
    int link_kind;               /* --link's enum xps_kind, 0 without */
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
"  --cpu m68020|host    run the firmware image on the emulated 68020 (default;\n"
"                       $SENKO_CPU changes it) or the same sources compiled\n"
"                       for this host (fast)\n"
"  --image FILE         the 68020 firmware image (default: senko-fw.elf beside\n"
"                       senko-emu, or $(PREFIX)/lib/senko/senko-fw.elf)\n"
"  --grid X0,Y0,X1,Y1,Z,STEP  work-plane grid (metres, whole mm): CSV\n"
"                       \"x,y,z,lux\" on stdout, y outer, x inner, normal up;\n"
"                       Em, Emin, Emax, U0 on stderr (and --stats)\n"
"  --view normal|falsecolor   falsecolor: illuminance on a colour ramp, with\n"
"                       isolux lines and a legend\n"
"  --scale LUX          false colour: lux at the top of the ramp (default:\n"
"                       the scene's exposure)\n"
"  --contours N         false colour: N isolux lines, 0 to 20 (default 8)\n"
"  --core-words N       core size in 16-bit words (default %u, at most %u)\n"
"  --stack-words N      words of core reserved for the stack (default %u on the\n"
"                       68020, %u on the host)\n"
"  --link SPEC          serve frames over a link: stdio, pty, tcp:ADDR:PORT,\n"
"                       unix:PATH, tty:PATH[@BAUD]\n"
"  --baud N             emulated line speed (default: unthrottled)\n"
"  --line-noise ber=R[,drop=R][,seed=N]   emulated line noise\n"
"  --link-timeout S     after the run, wait at most S seconds for a host\n"
"                       to attach (default 60; 0 = for ever)\n"
"  --max-events N       stop the machine (fault, exit 3) after N port accesses\n"
"  --max-insns N        stop the 68020 (fault, exit 3) after N instructions\n"
"  --profile FILE       68020: instructions per function, written after the run\n"
"  --regs               print every device register at halt (stderr)\n"
"  --help, --version\n"
"\n"
"Exit codes: 0 done, 1 usage, 2 bad scene, 3 core exhausted or machine fault,\n"
"4 link failure.\n",
            MACH_CORE_DEFAULT, MACH_CORE_MAX, EMU_STACK_M68020, MACH_STACK_DEFAULT);
}

/* A one-line usage error (exit 1). */
static int emu_bad1(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int emu_bad1(const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "senko-emu: ");
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\n");
    return 1;
}

/* --grid X0,Y0,X1,Y1,Z,STEP: six numbers, metres, whole millimetres within
 * +-32.767 m; X1 >= X0, Y1 >= Y0, STEP > 0, at most EMU_GRID_MAX points. */
#define EMU_GRID_MAX 100000L
static int emu_grid(const char *spec, int32_t mm[6])
{
    static const char *const what[6] = {"X0", "Y0", "X1", "Y1", "Z", "STEP"};
    const char *p = spec;
    for (int k = 0; k < 6; k++) {
        char *end;
        errno = 0;
        double v = strtod(p, &end);
        if (end == p || errno || !(v - v == 0) || (k < 5 && *end != ',') || (k == 5 && *end))
            return emu_bad1("--grid %s: expected X0,Y0,X1,Y1,Z,STEP (six numbers, metres)", spec);
        double m = v * 1000;
        if (fabs(m) > 32767.0001)
            return emu_bad1("--grid %s: %s %g is beyond +-32.767 m", spec, what[k], v);
        if (fabs(m - floor(m + 0.5)) > 1e-6)
            return emu_bad1("--grid %s: %s %g is not a whole millimetre", spec, what[k], v);
        mm[k] = (int32_t)floor(m + 0.5);
        p = end + 1;
    }
    if (mm[2] < mm[0])
        return emu_bad1("--grid %s: X1 is less than X0", spec);
    if (mm[3] < mm[1])
        return emu_bad1("--grid %s: Y1 is less than Y0", spec);
    if (mm[5] <= 0)
        return emu_bad1("--grid %s: STEP must be above 0", spec);
    long nx = (mm[2] - mm[0]) / mm[5] + 1, ny = (mm[3] - mm[1]) / mm[5] + 1;
    if (nx * ny > EMU_GRID_MAX)
        return emu_bad1("--grid %s: %ld x %ld = %ld points; at most %ld", spec, nx, ny, nx * ny,
                        EMU_GRID_MAX);
    return 0;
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
    /* the default CPU: the 68020, or $SENKO_CPU (host or m68020), which the
     * test suite sets to host for the runs that are not about the CPU */
    {
        const char *env = getenv("SENKO_CPU");
        o->cpu = env && !strcmp(env, "host") ? MACH_CPU_HOST : MACH_CPU_M68020;
    }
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
                !strcmp(name, "--link-timeout") || !strcmp(name, "--cpu") ||
                !strcmp(name, "--image") || !strcmp(name, "--max-insns") ||
                !strcmp(name, "--profile") ||
                !strcmp(name, "--output") || !strcmp(name, "--max-events") ||
                !strcmp(name, "--grid") || !strcmp(name, "--view") || !strcmp(name, "--scale") ||
                !strcmp(name, "--contours");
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
        } else if (!strcmp(name, "--grid")) {
            if (emu_grid(val, o->grid_mm) != 0)
                return 1;
            o->grid = 1;
            o->grid_spec = val;
        } else if (!strcmp(name, "--view")) {
            if (!strcmp(val, "normal"))
                o->falsecolor = 0;
            else if (!strcmp(val, "falsecolor"))
                o->falsecolor = 1;
            else
                return emu_bad1("--view %s: must be normal or falsecolor", val);
            o->view_given = 1;
        } else if (!strcmp(name, "--scale")) {
            char *end;
            errno = 0;
            double v = strtod(val, &end);
            if (end == val || *end || errno || !(v > 0 && v < 32768))
                return emu_bad1("--scale %s: must be a number of lux above 0 and below 32768", val);
            double q = floor(v * 65536 + 0.5);
            o->scale_q16 = (uint32_t)(q < 1 ? 1 : q > 2147483647.0 ? 2147483647.0 : q);
            o->scale_given = 1;
        } else if (!strcmp(name, "--contours")) {
            char *end;
            errno = 0;
            unsigned long n = strtoul(val, &end, 10);
            if (val[0] < '0' || val[0] > '9' || *end || errno || n > 20)
                return emu_bad1("--contours %s: must be a whole number 0 to 20", val);
            o->contours = (uint32_t)n;
            o->contours_given = 1;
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
            o->stack_set = 1;
        } else if (!strcmp(name, "--cpu")) {
            if (!strcmp(val, "m68020"))
                o->cpu = MACH_CPU_M68020;
            else if (!strcmp(val, "host"))
                o->cpu = MACH_CPU_HOST;
            else
                return emu_bad("--cpu %s: must be m68020 or host", val);
        } else if (!strcmp(name, "--image")) {
            o->image = val;
        } else if (!strcmp(name, "--profile")) {
            o->profile = val;
        } else if (!strcmp(name, "--max-insns")) {
            if (emu_number(name, val, 1, (unsigned long)-1, &o->max_insns))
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
            o->link_kind = spec.kind;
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
    if (!o->stack_set)
        o->stack_words = o->cpu == MACH_CPU_M68020 ? EMU_STACK_M68020 : MACH_STACK_DEFAULT;
    if (o->cpu == MACH_CPU_HOST && (o->image || o->max_insns || o->profile))
        return emu_bad("%s: only with --cpu m68020",
                       o->image ? "--image" : o->max_insns ? "--max-insns" : "--profile");
    if (o->grid && o->probe)
        return emu_bad1("--grid and --probe: one lux-meter run at a time");
    if (o->falsecolor && o->probe)
        return emu_bad1("--view falsecolor makes a picture; --probe makes none");
    if ((o->scale_given || o->contours_given) && !o->falsecolor)
        return emu_bad1("%s: only with --view falsecolor", o->scale_given ? "--scale" : "--contours");
    if (!o->contours_given)
        o->contours = 8;
    if (o->link_kind == XPS_STDIO && o->stats && strcmp(o->stats, "-") == 0)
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
    if (wr(tmp, HW_DSP_WIDTH, HW_DSP_HEIGHT, dpy_frame(m), DPY_STRIDE) != 0) {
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

/* --- the 68020 image: --image, $SENKO_FW_IMAGE, beside the program, or the
 * installed copy in ../lib/senko/ -------------------------------------------- */

static int emu_exists(const char *p)
{
    return access(p, R_OK) == 0;
}

static const char *emu_find_image(const struct emu_opts *o, char *buf, size_t n)
{
    const char *env = getenv("SENKO_FW_IMAGE");
    char exe[4096];
    ssize_t k;
    if (o->image)
        return o->image;
    if (env && *env)
        return env;
    k = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (k > 0) {
        exe[k] = 0;
        char *slash = strrchr(exe, '/');
        if (slash) {
            *slash = 0;
            snprintf(buf, n, "%s/senko-fw.elf", exe);
            if (emu_exists(buf))
                return buf;
            snprintf(buf, n, "%s/../lib/senko/senko-fw.elf", exe);
            if (emu_exists(buf))
                return buf;
        }
    }
    return NULL;
}

static void emu_json_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"' || *s == '\\')
            fputc('\\', f);
        if ((unsigned char)*s >= 0x20)
            fputc(*s, f);
    }
    fputc('"', f);
}

static double emu_ms(uint64_t ns)
{
    return (double)ns / 1e6;
}

/* The estimate of a real 68020's time: instructions x cycles per
 * instruction / clock.  EMU_M68020_MHZ: the 68020's 16.67 MHz part (1984);
 * EMU_M68020_CPI: Motorola's own figure for typical code on it (docs/
 * machine.md says where both come from, and why senko's code, rich in
 * 32 x 32 -> 64-bit multiplies, runs slower than that). */
#define EMU_M68020_MHZ 16.67
#define EMU_M68020_CPI 6.0
static double emu_m68020_ms(uint64_t insns)
{
    return (double)insns * EMU_M68020_CPI / (EMU_M68020_MHZ * 1e3);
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

/* A device register (docs/machine.md: the register tables), 0 if none. */
static uint64_t emu_reg(const struct machine *m, const char *dev, const char *reg, unsigned ix)
{
    uint64_t v = 0;
    return mach_examine(m, dev, reg, ix, &v) == 0 ? v : 0;
}

/* Whether the firmware recorded measurement key k on the front panel. */
static int emu_measured(const struct machine *m, unsigned key)
{
    return (emu_reg(m, "PNL", "MEASURED", 0) >> key) & 1;
}

static uint32_t emu_measure(const struct machine *m, unsigned key)
{
    return emu_measured(m, key) ? (uint32_t)emu_reg(m, "PNL", "MEASURE", key) : 0;
}

/* A lux value (Q40.24) measured as two halves, keys lo and lo + 1. */
static double emu_lux(const struct machine *m, unsigned lo)
{
    uint64_t v = (uint64_t)emu_measure(m, lo + 1) << 32 | emu_measure(m, lo);
    return (double)(int64_t)v / 16777216.0;
}

static void emu_json(FILE *f, const struct machine *m, const struct emu_opts *o, int rc)
{
    static const char *const phase[HW_PH_COUNT] = {"boot", "read", "prepare", "pass1",
                                                   "pass2", "probe", "done"};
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
    fprintf(f, "  \"cpu\": \"%s\",\n", m->cpu->name);
    {
        struct mach_cpu_info ci;
        mach_cpu_info(m, &ci);
        if (m->cfg.cpu == MACH_CPU_M68020) {
            fprintf(f, "  \"image\": ");
            emu_json_str(f, m->cfg.image ? m->cfg.image : "");
            fprintf(f, ",\n");
            fprintf(f, "  \"image_words\": %u,\n", ci.image_words);
            fprintf(f, "  \"code_words\": %u,\n", ci.code_words);
            fprintf(f, "  \"resident_code_words\": %u,\n", ci.resident_code_words);
            fprintf(f, "  \"overlay_words\": %u,\n", ci.overlay_words);
            fprintf(f, "  \"drum_words\": %u,\n", ci.drum_words);
            /* everything the image holds: the resident part and every overlay */
            fprintf(f, "  \"program_words\": %u,\n",
                    ci.image_words - ci.overlay_words + ci.drum_words);
            fprintf(f, "  \"overlay_loads\": %llu,\n", (unsigned long long)ci.overlay_loads);
            fprintf(f, "  \"overlay_words_loaded\": %llu,\n",
                    (unsigned long long)ci.overlay_words_loaded);
            fprintf(f, "  \"overlays\": {");
            for (k = 0; k < ci.noverlays; k++)
                fprintf(f, "%s\"%s\": {\"words\": %u, \"code_words\": %u, \"loads\": %llu}",
                        k ? ", " : "", ci.ovl[k].name, ci.ovl[k].words, ci.ovl[k].code_words,
                        (unsigned long long)ci.ovl[k].loads);
            fprintf(f, "},\n");
            fprintf(f, "  \"unicorn_stand_ins\": %s,\n", m68_unicorn_stock() ? "false" : "true");
            fprintf(f, "  \"insns\": %llu,\n", (unsigned long long)mach_insns(m));
            fprintf(f, "  \"phase_insns\": {");
            for (k = 0; k < HW_PH_COUNT; k++)
                fprintf(f, "%s\"%s\": %llu", k ? ", " : "", phase[k],
                        (unsigned long long)emu_reg(m, "PNL", "PHASE_INSNS", k));
            fprintf(f, "},\n");
            /* a 1984-class 68020: docs/machine.md gives the clock and the
             * instruction rate these figures assume */
            fprintf(f, "  \"m68020_clock_mhz\": %.2f,\n", EMU_M68020_MHZ);
            fprintf(f, "  \"m68020_cycles_per_insn\": %.1f,\n", EMU_M68020_CPI);
            fprintf(f, "  \"m68020_est_ms\": %.1f,\n", emu_m68020_ms(mach_insns(m)));
            fprintf(f, "  \"m68020_est_phase_ms\": {");
            for (k = 0; k < HW_PH_COUNT; k++)
                fprintf(f, "%s\"%s\": %.1f", k ? ", " : "", phase[k],
                        emu_m68020_ms(emu_reg(m, "PNL", "PHASE_INSNS", k)));
            fprintf(f, "},\n");
        }
    }
    fprintf(f, "  \"probe\": %s,\n", o->probe ? "true" : "false");
    fprintf(f, "  \"core_words_limit\": %u,\n", m->cfg.core_words);
    fprintf(f, "  \"core_words_peak\": %u,\n", mach_core_peak(m));
    fprintf(f, "  \"stack_words_limit\": %u,\n", m->cfg.stack_words);
    fprintf(f, "  \"stack_words_peak\": %u,\n", m->stack_peak);
    fprintf(f, "  \"heap_words_limit\": %u,\n", m->cfg.core_words - m->data_base);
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
    fprintf(f, "  \"read_ms\": %.3f,\n", emu_ms(emu_reg(m, "PNL", "PHASE_NS", HW_PH_READ)));
    fprintf(f, "  \"prepare_ms\": %.3f,\n",
            emu_ms(emu_reg(m, "PNL", "PHASE_NS", HW_PH_PREPARE)));
    fprintf(f, "  \"pass1_ms\": %.3f,\n", emu_ms(emu_reg(m, "PNL", "PHASE_NS", HW_PH_PASS1)));
    fprintf(f, "  \"pass2_ms\": %.3f,\n", emu_ms(emu_reg(m, "PNL", "PHASE_NS", HW_PH_PASS2)));
    fprintf(f, "  \"probe_ms\": %.3f,\n", emu_ms(emu_reg(m, "PNL", "PHASE_NS", HW_PH_PROBE)));
    fprintf(f, "  \"output_ms\": %.3f,\n", o->out_ms);
    fprintf(f, "  \"output_cpu_ms\": %.3f,\n", o->out_cpu_ms);
    fprintf(f, "  \"objects\": %u,\n", emu_measure(m, HW_MK_OBJECTS));
    fprintf(f, "  \"faces\": %u,\n", emu_measure(m, HW_MK_FACES));
    fprintf(f, "  \"lamps\": %u,\n", emu_measure(m, HW_MK_LAMPS));
    fprintf(f, "  \"pixels_lit\": %u,\n", emu_measure(m, HW_MK_PIXELS_LIT));
    fprintf(f, "  \"pixels_penumbra\": %u,\n", emu_measure(m, HW_MK_PIXELS_PENUMBRA));
    fprintf(f, "  \"pixels_umbra\": %u,\n", emu_measure(m, HW_MK_PIXELS_UMBRA));
    fprintf(f, "  \"lamp_evals\": %u,\n", emu_measure(m, HW_MK_LAMP_EVALS));
    fprintf(f, "  \"view\": \"%s\",\n", o->falsecolor ? "falsecolor" : "normal");
    if (o->grid && emu_measured(m, HW_MK_GRID_POINTS)) {
        double em = emu_lux(m, HW_MK_GRID_EM_LO), lo = emu_lux(m, HW_MK_GRID_EMIN_LO),
               hi = emu_lux(m, HW_MK_GRID_EMAX_LO);
        fprintf(f, "  \"grid_points\": %u,\n", emu_measure(m, HW_MK_GRID_POINTS));
        fprintf(f, "  \"grid_em\": %.9g,\n", em);
        fprintf(f, "  \"grid_emin\": %.9g,\n", lo);
        fprintf(f, "  \"grid_emax\": %.9g,\n", hi);
        fprintf(f, "  \"grid_u0\": %.9g,\n", em > 0 ? lo / em : 0);
    }
    fprintf(f, "  \"fb_reads\": %llu,\n", (unsigned long long)emu_reg(m, "DSP", "READS", 0));
    fprintf(f, "  \"fb_writes\": %llu,\n", (unsigned long long)emu_reg(m, "DSP", "WRITES", 0));
    fprintf(f, "  \"fb_erases\": %llu,\n", (unsigned long long)emu_reg(m, "DSP", "ERASES", 0));
    fprintf(f, "  \"fb_out_of_range\": %llu,\n",
            (unsigned long long)emu_reg(m, "DSP", "RANGE_ERRORS", 0));
    fprintf(f, "  \"frames\": %u,\n", dpy_frames(m));
    fprintf(f, "  \"events\": %llu,\n", (unsigned long long)mach_events(m));
    fprintf(f, "  \"phase_events\": {");
    for (k = 0; k < HW_PH_COUNT; k++)
        fprintf(f, "%s\"%s\": %llu", k ? ", " : "", phase[k],
                (unsigned long long)emu_reg(m, "PNL", "PHASE_EVENTS", k));
    fprintf(f, "},\n");
    fprintf(f, "  \"phase_ms\": {");
    for (k = 0; k < HW_PH_COUNT; k++)
        fprintf(f, "%s\"%s\": %.3f", k ? ", " : "", phase[k],
                emu_ms(emu_reg(m, "PNL", "PHASE_NS", k)));
    fprintf(f, "},\n");
    fprintf(f, "  \"measurements\": {");
    {
        uint64_t measured = emu_reg(m, "PNL", "MEASURED", 0);
        for (k = 1; k < HW_MK_COUNT; k++)
            if (measured & (1u << k))
                fprintf(f, "%s\"%u\": %u", (measured & ((1u << k) - 1)) ? ", " : "", k,
                        emu_measure(m, k));
    }
    fprintf(f, "},\n");
    fprintf(f, "  \"reader_bytes\": %llu,\n", (unsigned long long)emu_reg(m, "RDR", "BYTES", 0));
    fprintf(f, "  \"console_chars\": %llu,\n",
            (unsigned long long)emu_reg(m, "CON", "CHARS", 0));
    fprintf(f, "  \"printer_chars\": %llu\n",
            (unsigned long long)emu_reg(m, "LPT", "CHARS", 0));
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
    cfg.cpu = (enum mach_cpu_kind)o.cpu;
    cfg.entry = fw_main;
    cfg.max_insns = o.max_insns;
    if (cfg.cpu == MACH_CPU_M68020) {
        static char found[4200];
        cfg.image = emu_find_image(&o, found, sizeof found);
        if (!cfg.image) {
            fprintf(stderr, "senko-emu: cannot find the 68020 firmware image senko-fw.elf "
                    "(beside senko-emu, in ../lib/senko/, $SENKO_FW_IMAGE or --image FILE); "
                    "build it with make, or use --cpu host\n");
            return 1;
        }
    }
    cfg.core_words = (uint32_t)o.core_words;
    cfg.stack_words = (uint32_t)o.stack_words;
    cfg.max_events = o.max_events;
    /* --grid alone is a lux-meter run (no picture); with -o, --link or
     * --view the picture follows it */
    int picture = !o.probe && (!o.grid || o.out || o.ser.spec || o.view_given);
    cfg.switches = (uint16_t)((o.paper ? HW_SW_SHADING_PAPER : 0) |
                              (picture ? 0 : HW_SW_PROBE) |
                              (o.grid ? HW_SW_GRID : 0) |
                              (o.falsecolor ? HW_SW_FALSECOLOR : 0) |
                              (o.no_shadows ? HW_SW_NO_SHADOWS : 0) |
                              (o.per_pixel ? HW_SW_PER_PIXEL : 0));
    for (int k = 0; k < 6; k++)
        cfg.dials[HW_DIAL_GRID_X0 + k] = (uint16_t)o.grid_mm[k];
    cfg.dials[HW_DIAL_FC_SCALE_LO] = (uint16_t)o.scale_q16;
    cfg.dials[HW_DIAL_FC_SCALE_HI] = (uint16_t)(o.scale_q16 >> 16);
    cfg.dials[HW_DIAL_FC_CONTOURS] = (uint16_t)o.contours;
    cfg.tape[0] = o.scene;
    cfg.tape[1] = o.probe;
    /* --link stdio: standard output is the line, so the printer goes to
     * standard error rather than into the frame stream */
    if (o.link_kind == XPS_STDIO)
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

    if (o.profile && m68_profile_enable(m) != 0) {
        fprintf(stderr, "senko-emu: --profile: out of memory\n");
        mach_destroy(m);
        return 1;
    }
    rc = mach_run(m);
    if (o.profile) {
        FILE *pf = strcmp(o.profile, "-") == 0 ? stderr : fopen(o.profile, "w");
        if (!pf || m68_profile_write(m, pf) != 0 || (pf != stderr && fclose(pf) != 0)) {
            fprintf(stderr, "senko-emu: cannot write %s: %s\n", o.profile, strerror(errno));
            if (rc == MACH_EXIT_OK)
                rc = MACH_EXIT_USAGE;
        }
    }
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
