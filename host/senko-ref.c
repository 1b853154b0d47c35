/*
 * senko-ref -- the double-precision reference renderer (see ref.h).
 *
 *   senko-ref SCENE [-o FILE.png|.ppm] [--probe FILE | --grid X0,Y0,X1,Y1,Z,STEP]
 *                   [--no-shadows] [--edge-mask FILE.pgm [--edge-px D]] [--stats FILE|-]
 *                   [--view normal|falsecolor [--scale LUX] [--contours N]] [--lux-map FILE]
 *
 * Renders SCENE's 512x512 picture by SPEC.md's conventions (ray casting,
 * exact shadows, closed-form illuminance) when -o, --edge-mask or --stats
 * asks for it; --probe prints the direct illuminance (lux, all lamps,
 * shadows included unless --no-shadows, ambient excluded) at each line
 * "x y z nx ny nz" of FILE, one %.9g a line on stdout; --grid the same at
 * senko-emu --grid's points (whole millimetres, held to 2^-16 m as the
 * machine holds them, normal up) as "x,y,z,lux" CSV, the summary line (Em,
 * Emin, Emax, U0 = Emin/Em) on stderr.  --view falsecolor makes -o the
 * false-colour picture (ref_fc.c; no legend); --lux-map writes each
 * pixel's face and E (write_luxmap).  --edge-mask writes
 * 255 where the pixel centre is within D pixels (default 0.02) of a change
 * of the visible face (definition in ref_render.c), 0 elsewhere.
 * Exit codes: 0 done, 1 usage (or unreadable probe file, failed write),
 * 2 bad scene.
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ref.h"

static void usage(void)
{
    fprintf(stderr, "usage: senko-ref SCENE [-o FILE.png|.ppm] [--probe FILE | --grid X0,Y0,X1,Y1,Z,STEP]\n"
                    "                 [--no-shadows] [--edge-mask FILE.pgm [--edge-px D]] [--stats FILE|-]\n"
                    "                 [--view normal|falsecolor [--scale LUX] [--contours N]] [--lux-map FILE]\n");
}

static int probe(const struct ref_scene *s, const char *path, int shadows)
{
    FILE *fp = strcmp(path, "-") == 0 ? stdin : fopen(path, "r");
    if (!fp) {
        fprintf(stderr, "senko-ref: %s: %s\n", path, strerror(errno));
        return 1;
    }
    char line[1024];
    int ln = 0, rc = 0;
    while (fgets(line, sizeof line, fp)) {
        ln++;
        char *hash = strchr(line, '#');
        if (hash)
            *hash = 0;
        double v[6];
        int used = 0;
        char junk[2];
        int k = sscanf(line, "%lf %lf %lf %lf %lf %lf%n", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5], &used);
        if (k <= 0 && sscanf(line, " %1s", junk) != 1)
            continue; /* blank line */
        int ok = k == 6 && sscanf(line + used, " %1s", junk) != 1;
        for (int i = 0; ok && i < 6; i++)
            ok = isfinite(v[i]);
        ref_vec n = ref_v(v[3], v[4], v[5]);
        if (ok && !(ref_len(n) > 0))
            ok = 0;
        if (!ok) {
            fprintf(stderr, "senko-ref: %s:%d: expected \"x y z nx ny nz\" with a non-zero normal\n", path, ln);
            rc = 1;
            break;
        }
        n = ref_norm(n);
        ref_vec p = ref_v(v[0], v[1], v[2]);
        double e = 0;
        for (int l = 0; l < s->nlamps; l++)
            e += ref_lamp_lux(s, &s->lamps[l], p, n, -1, shadows, NULL);
        printf("%.9g\n", e);
    }
    if (fp != stdin)
        fclose(fp);
    fflush(stdout);
    return rc;
}

/* --grid X0,Y0,X1,Y1,Z,STEP (metres, whole millimetres): the firmware's
 * points, at the machine's 2^-16 m, upward normal; "x,y,z,lux" CSV on
 * stdout (%.9g lux), the summary on stderr. */
static int grid(const struct ref_scene *s, const char *spec, int shadows)
{
    long mm[6];
    const char *p = spec;
    for (int k = 0; k < 6; k++) {
        char *end;
        double v = strtod(p, &end);
        double m = v * 1000;
        if (end == p || (k < 5 && *end != ',') || (k == 5 && *end) || !(fabs(m) <= 32767.0001) ||
            fabs(m - floor(m + 0.5)) > 1e-6) {
            fprintf(stderr, "senko-ref: --grid %s: expected X0,Y0,X1,Y1,Z,STEP (metres, whole mm)\n", spec);
            return 1;
        }
        mm[k] = (long)floor(m + 0.5);
        p = end + 1;
    }
    if (mm[2] < mm[0] || mm[3] < mm[1] || mm[5] <= 0) {
        fprintf(stderr, "senko-ref: --grid %s: needs X1 >= X0, Y1 >= Y0, STEP > 0\n", spec);
        return 1;
    }
    long nx = (mm[2] - mm[0]) / mm[5] + 1, ny = (mm[3] - mm[1]) / mm[5] + 1;
    if (nx * ny > 100000) {
        fprintf(stderr, "senko-ref: --grid %s: more than 100000 points\n", spec);
        return 1;
    }
    double sum = 0, lo = 0, hi = 0;
    printf("x,y,z,lux\n");
    for (long j = 0; j < ny; j++)
        for (long i = 0; i < nx; i++) {
            long x = mm[0] + i * mm[5], y = mm[1] + j * mm[5];
            ref_vec pt = ref_v(round(x * 65.536) / 65536, round(y * 65.536) / 65536, round(mm[4] * 65.536) / 65536);
            double e = 0;
            for (int l = 0; l < s->nlamps; l++)
                e += ref_lamp_lux(s, &s->lamps[l], pt, ref_v(0, 0, 1), -1, shadows, NULL);
            printf("%.3f,%.3f,%.3f,%.9g\n", x / 1000.0, y / 1000.0, mm[4] / 1000.0, e);
            sum += e;
            if ((i | j) == 0 || e < lo)
                lo = e;
            if ((i | j) == 0 || e > hi)
                hi = e;
        }
    double em = sum / (double)(nx * ny);
    fprintf(stderr, "grid: %ld points (%ld x %ld), Em %.9g lx, Emin %.9g lx, Emax %.9g lx, U0 %.9g\n", nx * ny, nx, ny,
            em, lo, hi, em > 0 ? lo / em : 0);
    return fflush(stdout) == 0 ? 0 : 1;
}

/* --lux-map FILE: per pixel (rows top to bottom) the face seen (int32: -1
 * none, -2 - l lamp l's tube) and E (float64: ambient + the lamps' direct
 * illuminance on a face, 0 elsewhere), little-endian, after the line
 * "senko-lux 512 512". */
static int write_luxmap(const struct ref_scene *s, const char *path, int shadows)
{
    unsigned char *rgb = malloc(3 * REF_W * REF_H);
    double *lux = malloc(sizeof *lux * REF_W * REF_H);
    int *face = malloc(sizeof *face * REF_W * REF_H);
    FILE *fp = NULL;
    int rc = 1;
    if (rgb && lux && face && ref_falsecolor(s, shadows, 1, 0, rgb, lux, face) == 0 && (fp = fopen(path, "wb"))) {
        fprintf(fp, "senko-lux %d %d\n", REF_W, REF_H);
        rc = 0;
        for (int k = 0; k < REF_W * REF_H && rc == 0; k++) {
            int32_t f = face[k];
            if (fwrite(&f, 4, 1, fp) != 1 || fwrite(&lux[k], 8, 1, fp) != 1)
                rc = 1;
        }
        if (fclose(fp) != 0)
            rc = 1;
    }
    if (rc)
        fprintf(stderr, "senko-ref: cannot write %s\n", path);
    free(rgb);
    free(lux);
    free(face);
    return rc;
}

int main(int argc, char **argv)
{
    const char *scene = NULL, *out = NULL, *probe_file = NULL, *mask = NULL, *stats = NULL, *grid_spec = NULL;
    const char *luxmap = NULL;
    int falsecolor = 0, contours = 8;
    double scale = 0;
    int shadows = 1;
    double edge_px = REF_EDGE_PX;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        int more = i + 1 < argc;
        if (strcmp(a, "-o") == 0 && more)
            out = argv[++i];
        else if (strcmp(a, "--probe") == 0 && more)
            probe_file = argv[++i];
        else if (strcmp(a, "--grid") == 0 && more)
            grid_spec = argv[++i];
        else if (strcmp(a, "--lux-map") == 0 && more)
            luxmap = argv[++i];
        else if (strcmp(a, "--view") == 0 && more) {
            const char *v = argv[++i];
            if (strcmp(v, "falsecolor") != 0 && strcmp(v, "normal") != 0) {
                fprintf(stderr, "senko-ref: --view wants normal or falsecolor\n");
                return 1;
            }
            falsecolor = strcmp(v, "falsecolor") == 0;
        } else if (strcmp(a, "--scale") == 0 && more) {
            char *end;
            scale = strtod(argv[++i], &end);
            if (*end || !(scale > 0 && scale < 32768)) {
                fprintf(stderr, "senko-ref: --scale wants lux above 0, below 32768\n");
                return 1;
            }
        } else if (strcmp(a, "--contours") == 0 && more) {
            char *end;
            long n = strtol(argv[++i], &end, 10);
            if (*end || n < 0 || n > 20) {
                fprintf(stderr, "senko-ref: --contours wants 0 to 20\n");
                return 1;
            }
            contours = (int)n;
        }
        else if (strcmp(a, "--edge-mask") == 0 && more)
            mask = argv[++i];
        else if (strcmp(a, "--stats") == 0 && more)
            stats = argv[++i];
        else if (strcmp(a, "--edge-px") == 0 && more) {
            char *end;
            edge_px = strtod(argv[++i], &end);
            if (*end || !(edge_px >= 0 && edge_px <= 64)) {
                fprintf(stderr, "senko-ref: --edge-px wants a distance 0..64 pixels\n");
                return 1;
            }
        } else if (strcmp(a, "--no-shadows") == 0)
            shadows = 0;
        else if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            usage();
            return 0;
        } else if (a[0] == '-' && a[1] != 0) {
            fprintf(stderr, "senko-ref: unknown option or missing argument: %s\n", a);
            usage();
            return 1;
        } else if (!scene)
            scene = a;
        else {
            fprintf(stderr, "senko-ref: more than one scene: %s\n", a);
            usage();
            return 1;
        }
    }
    if (!scene || (!out && !probe_file && !mask && !stats && !grid_spec && !luxmap)) {
        if (scene)
            fprintf(stderr, "senko-ref: nothing to do (give -o, --probe, --grid, --edge-mask or --stats)\n");
        usage();
        return 1;
    }
    if (out) {
        size_t n = strlen(out);
        if (n < 4 || (strcmp(out + n - 4, ".png") != 0 && strcmp(out + n - 4, ".ppm") != 0)) {
            fprintf(stderr, "senko-ref: -o wants FILE.png or FILE.ppm: %s\n", out);
            return 1;
        }
    }
    struct ref_scene s;
    char err[512];
    if (ref_scene_load(scene, &s, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        return 2;
    }
    int rc = 0;
    if (probe_file && grid_spec) {
        fprintf(stderr, "senko-ref: --probe and --grid: one at a time\n");
        ref_scene_free(&s);
        return 1;
    }
    if (probe_file)
        rc = probe(&s, probe_file, shadows);
    if (grid_spec)
        rc = grid(&s, grid_spec, shadows);
    if (rc == 0 && (out || mask || stats)) {
        unsigned char *rgb = malloc(3 * REF_W * REF_H);
        unsigned char *edge = mask ? malloc(REF_W * REF_H) : NULL;
        if (!rgb || (mask && !edge)) {
            fprintf(stderr, "senko-ref: out of memory\n");
            return 1;
        }
        struct ref_stats st;
        struct timespec t0, t1;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        ref_render(&s, shadows, rgb, edge, edge_px, &st);
        if (falsecolor && ref_falsecolor(&s, shadows, scale > 0 ? scale : s.exposure, contours, rgb, NULL, NULL)) {
            fprintf(stderr, "senko-ref: out of memory\n");
            return 1;
        }
        clock_gettime(CLOCK_MONOTONIC, &t1);
        double ms = (double)(t1.tv_sec - t0.tv_sec) * 1e3 + (double)(t1.tv_nsec - t0.tv_nsec) / 1e6;
        fprintf(stderr, "senko-ref: %s: %d objects, %d faces, %d lamps, %.0f ms%s\n", scene, s.nobjects, s.nfaces,
                s.nlamps, ms, shadows ? "" : " (no shadows)");
        if (out && ref_img_write(out, REF_W, REF_H, 3, rgb) != 0)
            rc = 1;
        if (mask && ref_img_write(mask, REF_W, REF_H, 1, edge) != 0)
            rc = 1;
        if (stats) {
            FILE *fp = strcmp(stats, "-") == 0 ? stdout : fopen(stats, "w");
            if (!fp) {
                fprintf(stderr, "senko-ref: %s: %s\n", stats, strerror(errno));
                rc = 1;
            } else {
                fprintf(fp,
                        "{\"renderer\": \"senko-ref\", \"render_ms\": %.3f, \"objects\": %d, \"faces\": %d, "
                        "\"lamps\": %d, \"pixels_lit\": %ld, \"pixels_penumbra\": %ld, \"pixels_umbra\": %ld, "
                        "\"pixels_background\": %ld, \"pixels_lamp\": %ld, \"shadows\": %s, \"shading\": \"exact\"}\n",
                        ms, s.nobjects, s.nfaces, s.nlamps, st.pixels_lit, st.pixels_penumbra, st.pixels_umbra,
                        st.pixels_background, st.pixels_lamp, shadows ? "true" : "false");
                if (fp != stdout && fclose(fp) != 0)
                    rc = 1;
            }
        }
        free(rgb);
        free(edge);
    }
    if (rc == 0 && luxmap)
        rc = write_luxmap(&s, luxmap, shadows);
    ref_scene_free(&s);
    return rc;
}
