/*
 * fw.h -- the firmware's one machine-state struct.  fw_main keeps it in its
 * own stack frame, which is in core, so it is counted like every other word
 * the firmware uses.  The firmware has no other mutable state: no globals,
 * no statics (tests/check_firmware.sh checks the objects' sections).
 * Other modules keep their per-run state as blocks in core, found from here
 * by word index.
 */
#ifndef SENKO_FW_H
#define SENKO_FW_H

#include <stdint.h>
#include "core.h"

struct fw {
    struct core core;     /* the allocator (core.h) */
    uint16_t switches;    /* front-panel switches at start (HW_SW_*) */
    core_ix scene;        /* struct scn_scene (scene.h) */
    core_ix view;         /* camera set-up (view.h), lifetime SCENE */
    core_ix shadow;       /* shadow state (shadow.h), lifetimes LAMP/FRAME */
    /* pixel counters for --stats */
    uint32_t pixels_lit, pixels_penumbra, pixels_umbra;
    uint32_t lamp_evals;  /* pass 2's lamp-kernel evaluations (HW_MK_LAMP_EVALS) */
};

#endif
