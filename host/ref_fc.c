/*
 * ref_fc.c -- the reference's false-colour picture and lux map, by the
 * definitions of firmware/falsecolor.h (docs/lighting.md): per pixel
 * centre, what the picture sees (ref_ray_view); on a face, E = ambient +
 * the lamps' direct illuminance there (lamp colours and reflectance left
 * out), on the ramp from 0 to the scale S, black where the pixel's left or
 * upper neighbour is on the same face in another band floor(N E / S)
 * (at most N); the background colour where nothing is hit, white on a
 * tube.  No legend: the legend's box is the firmware's own.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ref.h"

/* falsecolor.h's ramp (CIELAB L* 17..90, hue 300..100 degrees, sRGB) */
static const unsigned char ramp[64][3] = {
    {28, 32, 105}, {20, 37, 109}, {9, 41, 112}, {0, 45, 113}, {1, 50, 112}, {0, 53, 112},
    {1, 57, 112}, {0, 60, 112}, {1, 64, 113}, {2, 67, 114}, {0, 70, 115}, {2, 74, 116},
    {0, 77, 118}, {2, 80, 119}, {1, 83, 121}, {2, 87, 122}, {3, 90, 124}, {1, 93, 126},
    {2, 97, 127}, {1, 100, 129}, {3, 103, 130}, {1, 106, 132}, {3, 110, 134}, {1, 113, 135},
    {3, 116, 137}, {1, 120, 138}, {3, 123, 140}, {5, 127, 141}, {2, 130, 142}, {3, 134, 143},
    {5, 137, 144}, {1, 141, 145}, {3, 144, 146}, {1, 148, 147}, {4, 151, 147}, {3, 155, 147},
    {3, 158, 147}, {4, 162, 146}, {17, 166, 145}, {26, 169, 144}, {34, 172, 143}, {41, 176, 141},
    {48, 179, 139}, {55, 183, 137}, {62, 186, 134}, {70, 190, 131}, {77, 193, 128}, {84, 196, 124},
    {92, 199, 120}, {100, 202, 115}, {108, 205, 110}, {116, 208, 105}, {125, 211, 99}, {133, 214, 92},
    {142, 217, 85}, {152, 219, 77}, {162, 222, 68}, {172, 224, 59}, {182, 226, 47}, {193, 228, 32},
    {205, 229, 3}, {217, 230, 2}, {230, 231, 1}, {242, 231, 2},
};

void ref_ramp(double t, unsigned char out[3])
{
    int k = t <= 0 ? 0 : t >= 1 ? 63 : (int)floor(64 * t);
    if (k > 63)
        k = 63;
    for (int c = 0; c < 3; c++)
        out[c] = ramp[k][c];
}

int ref_falsecolor(const struct ref_scene *s, int shadows, double scale, int n, unsigned char *rgb, double *lux,
                   int *facemap)
{
    struct ref_camera cam;
    ref_camera_init(s, &cam);
    int *face = malloc(sizeof *face * REF_W * REF_H);
    int *band = malloc(sizeof *band * REF_W * REF_H);
    if (!face || !band) {
        free(face);
        free(band);
        return -1;
    }
    for (int j = 0; j < REF_H; j++)
        for (int i = 0; i < REF_W; i++) {
            size_t ix = (size_t)j * REF_W + (size_t)i;
            ref_vec d = ref_camera_dir(&cam, i + 0.5, j + 0.5);
            double t, e = 0;
            int obj = -1, f = -1;
            unsigned char *px = rgb + 3 * ix;
            if (!ref_ray_view(s, cam.eye, d, &t, &obj, &f)) {
                f = -1;
                for (int c = 0; c < 3; c++)
                    px[c] = (unsigned char)s->background[c];
            } else if (f <= REF_FACE_LAMP) {
                px[0] = px[1] = px[2] = 255;
            } else {
                const struct ref_object *ob = &s->objects[obj];
                ref_vec p = ref_madd(cam.eye, t, d), nrm = ob->faces[f - ob->first_face].n;
                e = s->ambient;
                for (int l = 0; l < s->nlamps; l++)
                    e += ref_lamp_lux(s, &s->lamps[l], p, nrm, obj, shadows, NULL);
                double tt = e / scale;
                int b = n ? (int)floor(fmin(tt, 1) * n) : 0;
                band[ix] = b;
                int line = n && ((i > 0 && face[ix - 1] == f && band[ix - 1] != b) ||
                                 (j > 0 && face[ix - REF_W] == f && band[ix - REF_W] != b));
                if (line)
                    px[0] = px[1] = px[2] = 0;
                else
                    ref_ramp(tt, px);
            }
            face[ix] = f;
            if (lux)
                lux[ix] = e;
            if (facemap)
                facemap[ix] = f;
        }
    free(face);
    free(band);
    return 0;
}
