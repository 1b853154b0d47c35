/*
 * img.h -- pictures to and from files: PNG (through libpng) and binary PPM
 * (P6), 8-bit RGB.  Shared by senko-emu (-o), the display simulator's file
 * sink and the comparison tools.
 *
 * Pixels are rows of R, G, B bytes, row 0 at the top; `stride` is the bytes
 * from one row to the next (0 means 3 * w).  Writers go through a callback
 * (img_write_*_to) so a test can capture the bytes in memory; the path
 * versions write the file directly (callers wanting atomic files write a
 * temporary name and rename).  Every function returns 0, or -1 with a
 * message in img_error().
 */
#ifndef SENKO_IMG_H
#define SENKO_IMG_H

#include <stddef.h>
#include <stdint.h>

/* Called with consecutive pieces of the file; returns 0, or -1 to fail. */
typedef int (*img_sink_fn)(void *ctx, const void *data, size_t len);

int img_write_png_to(img_sink_fn fn, void *ctx, int w, int h, const uint8_t *rgb,
                     size_t stride);
int img_write_ppm_to(img_sink_fn fn, void *ctx, int w, int h, const uint8_t *rgb,
                     size_t stride);
int img_write_png(const char *path, int w, int h, const uint8_t *rgb, size_t stride);
int img_write_ppm(const char *path, int w, int h, const uint8_t *rgb, size_t stride);

/* By the name's ending: ".png" or ".ppm" (any case). */
enum img_kind { IMG_NONE = 0, IMG_PNG, IMG_PPM };
enum img_kind img_kind_of(const char *path);
int img_write(const char *path, int w, int h, const uint8_t *rgb, size_t stride);

/* Read a PNG (any bit depth or colour type, converted to 8-bit RGB) or a
 * P6 PPM with maxval 255, told apart by their first bytes.  *rgb is
 * malloc'd, 3 * w bytes a row; the caller frees it. */
int img_read(const char *path, int *w, int *h, uint8_t **rgb);
int img_read_mem(const void *data, size_t len, int *w, int *h, uint8_t **rgb);

/* The last failure's message. */
const char *img_error(void);

/* Writing a file so that nobody sees half of it: write to the name
 * img_temp_name gives, then img_commit.  The temporary sits beside path
 * and keeps its extension; when path already exists and is not a regular
 * file (a device such as /dev/null, a FIFO), the "temporary" is path itself
 * and img_commit does nothing, since renaming over it would replace it.
 * img_temp_name returns 0, or -1 when the name does not fit in n. */
int img_temp_name(const char *path, char *tmp, size_t n);
int img_commit(const char *tmp, const char *path); /* 0, or -1 with errno */
void img_discard(const char *tmp, const char *path); /* after a failed write */

#endif
