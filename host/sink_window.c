/*
 * sink_window.c -- the live display: a 512x512 SDL2 window showing the
 * frame memory as scan lines arrive.
 *
 * Invariants: the window's pixels are a copy of the receiver's mirror for
 * every row reported so far (rows are copied into an RGB24 shadow surface
 * at once; the window is refreshed from it at most every 16 ms and always at
 * frame end and finish).  Only this file calls SDL.  SDL is initialised
 * with the video subsystem only, and quit on close.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <SDL.h>

#include "sink.h"

struct win {
    struct sink s;
    SDL_Window *w;
    SDL_Surface *shadow;            /* RGB24, SINK_W x SINK_H */
    int dirty_lo, dirty_hi;         /* rows [lo, hi) not yet on screen */
    Uint32 last_present;
    int hold_ms, quit;
    uint32_t frame;
};

static void win_present(struct win *v)
{
    if (v->dirty_lo >= v->dirty_hi)
        return;
    SDL_Surface *ws = SDL_GetWindowSurface(v->w);
    if (!ws)
        return;
    SDL_Rect r = { 0, v->dirty_lo, SINK_W, v->dirty_hi - v->dirty_lo };
    SDL_BlitSurface(v->shadow, &r, ws, &r);
    SDL_UpdateWindowSurfaceRects(v->w, &r, 1);
    v->dirty_lo = SINK_H;
    v->dirty_hi = 0;
    v->last_present = SDL_GetTicks();
}

static int win_poll(struct sink *s)
{
    struct win *v = (struct win *)s;
    SDL_Event e;
    while (SDL_PollEvent(&e)) {
        if (e.type == SDL_QUIT)
            v->quit = 1;
        else if (e.type == SDL_KEYDOWN &&
                 (e.key.keysym.sym == SDLK_q || e.key.keysym.sym == SDLK_ESCAPE))
            v->quit = 1;
        else if (e.type == SDL_WINDOWEVENT && e.window.event == SDL_WINDOWEVENT_EXPOSED) {
            v->dirty_lo = 0;                     /* redraw everything */
            v->dirty_hi = SINK_H;
        }
    }
    if (SDL_GetTicks() - v->last_present >= 16)
        win_present(v);
    return v->quit;
}

static void win_title(struct win *v, const char *what)
{
    char t[96];
    snprintf(t, sizeof t, "senko-host - frame %u%s", (unsigned)v->frame, what);
    SDL_SetWindowTitle(v->w, t);
}

static void win_begin(struct sink *s, uint32_t frame)
{
    struct win *v = (struct win *)s;
    v->frame = frame;
    win_title(v, "");
}

static void win_line(struct sink *s, int y, int x0, int n, const uint8_t *fb)
{
    struct win *v = (struct win *)s;
    if (y < 0 || y >= SINK_H || x0 < 0 || n <= 0 || x0 + n > SINK_W)
        return;
    uint8_t *dst = (uint8_t *)v->shadow->pixels + (size_t)y * (size_t)v->shadow->pitch;
    memcpy(dst + 3 * x0, fb + (size_t)y * SINK_STRIDE + 3 * x0, (size_t)n * 3);
    if (y < v->dirty_lo)
        v->dirty_lo = y;
    if (y + 1 > v->dirty_hi)
        v->dirty_hi = y + 1;
    if (SDL_GetTicks() - v->last_present >= 16)
        win_present(v);
}

static int win_end(struct sink *s, uint32_t frame, const uint8_t *fb)
{
    struct win *v = (struct win *)s;
    /* the verified frame is the truth: show exactly it */
    for (int y = 0; y < SINK_H; y++)
        memcpy((uint8_t *)v->shadow->pixels + (size_t)y * (size_t)v->shadow->pitch,
               fb + (size_t)y * SINK_STRIDE, SINK_STRIDE);
    v->dirty_lo = 0;
    v->dirty_hi = SINK_H;
    v->frame = frame;
    win_present(v);
    win_title(v, " (complete)");
    return 0;
}

static void win_finish(struct sink *s, int ok)
{
    struct win *v = (struct win *)s;
    (void)ok;
    v->dirty_lo = 0;
    v->dirty_hi = SINK_H;
    win_present(v);
    if (v->quit)
        return;
    Uint32 t0 = SDL_GetTicks();
    while (!v->quit && (v->hold_ms < 0 || SDL_GetTicks() - t0 < (Uint32)v->hold_ms)) {
        win_poll(s);
        SDL_Delay(10);
    }
}

static void win_close(struct sink *s)
{
    struct win *v = (struct win *)s;
    if (v->shadow)
        SDL_FreeSurface(v->shadow);
    if (v->w)
        SDL_DestroyWindow(v->w);
    SDL_QuitSubSystem(SDL_INIT_VIDEO);
    SDL_Quit();
    free(v);
}

int sink_window_snapshot(struct sink *s, uint8_t *rgb)
{
    struct win *v = (struct win *)s;
    v->dirty_lo = 0;
    v->dirty_hi = SINK_H;
    win_present(v);
    SDL_Surface *ws = SDL_GetWindowSurface(v->w);
    if (!ws)
        return -1;
    SDL_Surface *c = SDL_ConvertSurfaceFormat(ws, SDL_PIXELFORMAT_RGB24, 0);
    if (!c)
        return -1;
    int ok = c->w >= SINK_W && c->h >= SINK_H;
    if (ok) {
        SDL_LockSurface(c);
        for (int y = 0; y < SINK_H; y++)
            memcpy(rgb + (size_t)y * SINK_STRIDE,
                   (uint8_t *)c->pixels + (size_t)y * (size_t)c->pitch, SINK_STRIDE);
        SDL_UnlockSurface(c);
    }
    SDL_FreeSurface(c);
    return ok ? 0 : -1;
}

struct sink *sink_window_new(int hold_ms, char *err, size_t errlen)
{
    SDL_SetHint(SDL_HINT_NO_SIGNAL_HANDLERS, "1");   /* senko-host handles signals */
    if (!getenv("SDL_VIDEODRIVER")) {
        const char *x11 = getenv("DISPLAY"), *wl = getenv("WAYLAND_DISPLAY");
        if ((!x11 || !*x11) && (!wl || !*wl)) {
            snprintf(err, errlen, "--window: no display to open a window on "
                     "(neither DISPLAY nor WAYLAND_DISPLAY is set)");
            return NULL;
        }
        if (!wl || !*wl)
            SDL_SetHint(SDL_HINT_VIDEODRIVER, "x11");   /* skip SDL's Wayland probe */
    }
    if (SDL_InitSubSystem(SDL_INIT_VIDEO) < 0) {
        snprintf(err, errlen, "--window: cannot open the display %s (%s)",
                 getenv("DISPLAY") ? getenv("DISPLAY") : "", SDL_GetError());
        return NULL;
    }
    /* SDL falls back to its invisible "offscreen" driver when there is no
     * display: that is no window.  A driver the user asked for is fine
     * (SDL_VIDEODRIVER=dummy in the tests). */
    const char *drv = SDL_GetCurrentVideoDriver();
    if (!getenv("SDL_VIDEODRIVER") && drv &&
        (strcmp(drv, "offscreen") == 0 || strcmp(drv, "dummy") == 0)) {
        snprintf(err, errlen, "--window: no display to open a window on (DISPLAY=%s)",
                 getenv("DISPLAY") ? getenv("DISPLAY") : "unset");
        SDL_QuitSubSystem(SDL_INIT_VIDEO);
        return NULL;
    }
    struct win *v = calloc(1, sizeof *v);
    if (!v) {
        snprintf(err, errlen, "--window: out of memory");
        SDL_QuitSubSystem(SDL_INIT_VIDEO);
        return NULL;
    }
    v->s.name = "window";
    v->s.frame_begin = win_begin;
    v->s.line = win_line;
    v->s.frame_end = win_end;
    v->s.poll = win_poll;
    v->s.finish = win_finish;
    v->s.close = win_close;
    v->hold_ms = hold_ms;
    v->dirty_lo = SINK_H;
    v->w = SDL_CreateWindow("senko-host", SDL_WINDOWPOS_UNDEFINED, SDL_WINDOWPOS_UNDEFINED,
                            SINK_W, SINK_H, 0);
    v->shadow = SDL_CreateRGBSurfaceWithFormat(0, SINK_W, SINK_H, 24, SDL_PIXELFORMAT_RGB24);
    if (!v->w || !v->shadow) {
        snprintf(err, errlen, "--window: cannot open the window (%s)", SDL_GetError());
        win_close(&v->s);
        return NULL;
    }
    SDL_FillRect(v->shadow, NULL, 0);
    v->dirty_hi = SINK_H;
    v->dirty_lo = 0;
    win_present(v);
    win_title(v, " (waiting for the machine)");
    return &v->s;
}
