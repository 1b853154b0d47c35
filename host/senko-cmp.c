/*
 * senko-cmp -- compare two pictures per channel.
 *
 *   senko-cmp A.png B.png [--mask MASK.pgm] [--json FILE|-]
 *             [--require-within1 SHARE] [--max-off N]
 *
 * A and B: PNG or binary PNM of the same size.  MASK (optional, same
 * size, gray): pixels where it is non-zero are "inside the mask" (e.g.
 * senko-ref's edge mask), excluded from the off-by-more-than-8 count.
 * Measures: share of pixels whose every channel is within 1 level (all
 * pixels, and outside the mask), number of pixels outside the mask with
 * some channel more than 8 levels off, the worst channel difference
 * outside and inside the mask, the mean absolute channel difference.
 * Prints one summary line on stderr (stdout when no --json), optionally
 * JSON.  Exit: 0 ran (and met the --require-within1 / --max-off limits
 * when given), 1 a limit failed, 2 usage or unreadable/mismatched input.
 * --require-within1 applies to the share outside the mask; --max-off N
 * fails when more than N pixels outside the mask are more than 8 off.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ref.h"

/* A file name as a JSON string. */
static void json_str(FILE *fp, const char *v)
{
    putc('"', fp);
    for (; *v; v++) {
        unsigned char ch = (unsigned char)*v;
        if (ch == '"' || ch == '\\')
            fprintf(fp, "\\%c", ch);
        else if (ch < 0x20)
            fprintf(fp, "\\u%04x", ch);
        else
            putc(ch, fp);
    }
    putc('"', fp);
}

static void usage(void)
{
    fprintf(stderr, "usage: senko-cmp A.png B.png [--mask MASK.pgm] [--json FILE|-]\n"
                    "                 [--require-within1 SHARE] [--max-off N]\n");
}

int main(int argc, char **argv)
{
    const char *fa = NULL, *fb = NULL, *fm = NULL, *fj = NULL;
    double req_within1 = -1;
    long max_off = -1;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        int more = i + 1 < argc;
        char *end;
        if (strcmp(a, "--mask") == 0 && more)
            fm = argv[++i];
        else if (strcmp(a, "--json") == 0 && more)
            fj = argv[++i];
        else if (strcmp(a, "--require-within1") == 0 && more) {
            req_within1 = strtod(argv[++i], &end);
            if (*end || req_within1 < 0 || req_within1 > 1) {
                fprintf(stderr, "senko-cmp: --require-within1 wants a share 0..1\n");
                return 2;
            }
        } else if (strcmp(a, "--max-off") == 0 && more) {
            max_off = strtol(argv[++i], &end, 10);
            if (*end || max_off < 0) {
                fprintf(stderr, "senko-cmp: --max-off wants a count >= 0\n");
                return 2;
            }
        } else if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            usage();
            return 0;
        } else if (a[0] == '-' && a[1] != 0) {
            fprintf(stderr, "senko-cmp: unknown option or missing argument: %s\n", a);
            usage();
            return 2;
        } else if (!fa)
            fa = a;
        else if (!fb)
            fb = a;
        else {
            usage();
            return 2;
        }
    }
    if (!fa || !fb) {
        usage();
        return 2;
    }
    char err[512];
    int wa, ha, wb, hb, wm = 0, hm = 0;
    unsigned char *A, *B, *M = NULL;
    if (ref_img_read(fa, 3, &wa, &ha, &A, err, sizeof err) != 0) {
        fprintf(stderr, "senko-cmp: %s\n", err);
        return 2;
    }
    if (ref_img_read(fb, 3, &wb, &hb, &B, err, sizeof err) != 0) {
        fprintf(stderr, "senko-cmp: %s\n", err);
        free(A);
        return 2;
    }
    if (fm && ref_img_read(fm, 1, &wm, &hm, &M, err, sizeof err) != 0) {
        fprintf(stderr, "senko-cmp: %s\n", err);
        free(A);
        free(B);
        return 2;
    }
    if (wa != wb || ha != hb || (M && (wm != wa || hm != ha))) {
        fprintf(stderr, "senko-cmp: sizes differ: %s %dx%d, %s %dx%d%s\n", fa, wa, ha, fb, wb, hb,
                M ? " (or the mask's)" : "");
        free(A);
        free(B);
        free(M);
        return 2;
    }
    long n = (long)wa * ha, within1 = 0, out_n = 0, out_within1 = 0, off8_out = 0, off8_in = 0, in_n = 0;
    int worst_out = 0, worst_in = 0;
    double sum = 0;
    for (long i = 0; i < n; i++) {
        int w = 0;
        for (int c = 0; c < 3; c++) {
            int d = abs((int)A[3 * i + c] - (int)B[3 * i + c]);
            sum += d;
            if (d > w)
                w = d;
        }
        int inside = M && M[i] != 0;
        if (w <= 1)
            within1++;
        if (inside) {
            in_n++;
            if (w > worst_in)
                worst_in = w;
            if (w > 8)
                off8_in++;
        } else {
            out_n++;
            if (w <= 1)
                out_within1++;
            if (w > worst_out)
                worst_out = w;
            if (w > 8)
                off8_out++;
        }
    }
    double share = n ? (double)within1 / (double)n : 1;
    double share_out = out_n ? (double)out_within1 / (double)out_n : 1;
    double mean = n ? sum / (3.0 * (double)n) : 0;
    int fail = (req_within1 >= 0 && share_out < req_within1) || (max_off >= 0 && off8_out > max_off);
    FILE *hum = fj ? stderr : stdout;
    fprintf(hum,
            "senko-cmp: %s vs %s: within 1 level %.4f%% (outside mask %.4f%%), >8 off outside mask %ld, "
            "worst outside %d, inside %d (%ld masked px), mean abs %.4f%s\n",
            fa, fb, 100 * share, 100 * share_out, off8_out, worst_out, worst_in, in_n, mean, fail ? " FAIL" : "");
    if (fj) {
        FILE *fp = strcmp(fj, "-") == 0 ? stdout : fopen(fj, "w");
        if (!fp) {
            perror(fj);
            fail = 2;
        } else {
            fputs("{\"a\": ", fp);
            json_str(fp, fa);
            fputs(", \"b\": ", fp);
            json_str(fp, fb);
            fprintf(fp,
                    ", \"pixels\": %ld, \"masked_pixels\": %ld, \"within1\": %.6f, "
                    "\"within1_outside_mask\": %.6f, \"off8_outside_mask\": %ld, \"off8_inside_mask\": %ld, "
                    "\"worst_outside_mask\": %d, \"worst_inside_mask\": %d, \"mean_abs\": %.6f, \"pass\": %s}\n",
                    n, in_n, share, share_out, off8_out, off8_in, worst_out, worst_in, mean, fail ? "false" : "true");
            if (fp != stdout)
                fclose(fp);
        }
    }
    free(A);
    free(B);
    free(M);
    return fail;
}
