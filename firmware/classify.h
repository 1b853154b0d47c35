/*
 * classify.h -- face classes against each lamp (PAPER.md 3.3).
 *   a) front to both ends; b) front to one end only: only the part of the
 *   lamp in front of the face's plane lights it; c) back to both: unlit.
 */
#ifndef SENKO_CLASSIFY_H
#define SENKO_CLASSIFY_H

#include <stdint.h>
#include "fixed.h"

struct fw;

enum cls_class { CLS_A = 0, CLS_B = 1, CLS_C = 2 };

/* Who: fw_main, once after the scene is read, before shd_prepare.
 * Classifies every face against every lamp (lifetime CORE_LAMP). */
void cls_prepare(struct fw *fw);

/* Class of face f against lamp l, and the lit part of the lamp in metres
 * Q8.24 (fixed.h's lamp parameter) from its q1 end: [*s0, *s1] (the whole
 * lamp for class a, the part in front of the face's plane for b, s0 == s1
 * for c). */
enum cls_class cls_face(struct fw *fw, unsigned l, unsigned f, int32_t *s0, int32_t *s1);

/* The same for an arbitrary plane through p with unit normal n (Q2.30):
 * the lux meter's case.  Returns the class. */
enum cls_class cls_clip(struct fw *fw, unsigned l, const struct fx_vec *p, const struct fx_vec *n,
                        int32_t *s0, int32_t *s1);

#endif
