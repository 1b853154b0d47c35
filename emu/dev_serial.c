/*
 * dev_serial.c -- the serial line device: carries the display's frame
 * memory to a host over a link (link/xport.h) speaking the senko link
 * protocol (link/proto.h, docs/protocol.md), with optional emulated baud
 * rate (8N1: 10 bit times a byte, both directions) and line noise (bit flips
 * and dropped bytes, deterministic for a seed, both directions).
 *
 * A device like the others (struct mach_dev dev_serial), with no ports the
 * firmware sees: senko-emu adds it to the machine (serial_open calls
 * mach_add_device), it observes the display (dev_display.h), serves after
 * the run in its finish routine and closes the link in its close routine.
 *
 * Invariants:
 *  - The firmware never waits for the link.  The display's callbacks (on
 *    the machine's thread) only copy the changed row into ser.fb and mark
 *    it, under ser.mu, which the link thread holds only for such copies.
 *  - Everything else -- transport, protocol, throttling, noise -- runs on
 *    the link thread; the machine's thread touches it only in serial_open,
 *    ser_finish (which joins the thread) and ser_close.
 *  - Every wait is bounded: the link thread polls in steps of <= 10 ms;
 *    ser_finish waits for a host at most --link-timeout (or
 *    SENKO_LINK_TIMEOUT) seconds
 *    (default 60; 0 = for ever) with no host attached and talking.
 *  - Pure garbage from the host is a link failure (exit 4) within the
 *    protocol's garbage limits (16 KB or 5 s without one valid packet); if
 *    the firmware is still running, the process exits 4 at once.
 */
#include <errno.h>
#include <inttypes.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "dev_display.h"
#include "dev_serial.h"
#include "machine.h"
#include "proto.h"
#include "xport.h"

#define SER_TIMEOUT_DEFAULT 60   /* s: SENKO_LINK_TIMEOUT */
#define SER_STEP_MS 5            /* link thread's longest sleep */
#define SER_EVQ 64

struct ser_ev { int type; uint32_t arg; };

struct ser {
    struct machine *m;
    const uint8_t *frame;        /* the display's frame memory (dpy_frame) */
    struct serial_cfg cfg;
    char spec[256];
    struct xport *x;
    struct proto_tx *tx;
    pthread_t th;
    int th_started, mu_ready;
    /* shared with the machine's thread, under mu */
    pthread_mutex_t mu;
    uint8_t dirty[PROTO_H];
    struct ser_ev ev[SER_EVQ];
    int nev;
    int halted, halt_code, stop;
    /* the link thread's */
    int done, rc, attached, host_final, announced;
    int told;                    /* the machine's halt passed to the protocol */
    uint64_t gone_at;            /* when the last host went (no busy re-accept) */
    uint64_t t_idle;             /* since when no host has been talking to us */
    uint64_t timeout_ms;
    uint64_t rng_down, rng_up;
    double credit_down, credit_up;
    uint64_t t_credit;
    uint8_t pend[4096];          /* noised bytes waiting for the transport */
    size_t npend;
    uint8_t inq[8192];           /* received, waiting for line time (baud) */
    size_t nin;
    uint64_t frames_sent;
    char msg[300];
    uint8_t fb[PROTO_FRAME_BYTES]; /* the frame memory as of the last notice */
};

static uint64_t ser_now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000u + (uint64_t)ts.tv_nsec / 1000000u;
}

/* ---- --line-noise ---------------------------------------------------------- */

int serial_parse_noise(const char *arg, struct serial_cfg *cfg)
{
    static const char *const keys[3] = { "ber", "drop", "seed" };
    double rate[2] = { 0, 0 };
    unsigned long long seed = 1;
    int seen[3] = { 0, 0, 0 };
    const char *why = "";
    char twice[32];
    for (const char *f = arg;; f++) {
        /* one field: KEY=VALUE up to the next ',' or the end */
        const char *end = strchr(f, ',');
        size_t n = end ? (size_t)(end - f) : strlen(f);
        const char *eq = memchr(f, '=', n);
        char v[64];
        int k = -1;
        if (n == 0) {
            why = ": an empty field";
            goto bad;
        }
        for (int i = 0; eq && i < 3; i++)
            if ((size_t)(eq - f) == strlen(keys[i]) && !memcmp(f, keys[i], strlen(keys[i])))
                k = i;
        size_t vl = eq ? n - (size_t)(eq - f) - 1 : 0;
        if (k < 0 || vl == 0 || vl >= sizeof v)
            goto bad;
        if (seen[k]) {
            snprintf(twice, sizeof twice, ": %s= given twice", keys[k]);
            why = twice;
            goto bad;
        }
        seen[k] = 1;
        memcpy(v, eq + 1, vl);
        v[vl] = 0;
        char *stop;
        errno = 0;
        if (k < 2) {
            if (strspn(v, "0123456789.eE+-") != vl)
                goto bad;
            double d = strtod(v, &stop);
            if (*stop || errno || !(d >= 0 && d <= 0.5))
                goto bad;
            rate[k] = d;
        } else {
            if (strspn(v, "0123456789") != vl)
                goto bad;
            seed = strtoull(v, &stop, 10);
            if (*stop || errno)
                goto bad;
        }
        if (!end)
            break;
        f = end;
    }
    if (!seen[0])
        goto bad;
    cfg->ber = rate[0];
    cfg->drop = rate[1];
    cfg->seed = (unsigned long)seed;
    cfg->noise = 1;
    return 0;
bad:
    fprintf(stderr, "senko-emu: --line-noise %s%s: expected ber=R[,drop=R][,seed=N], each once, "
                    "with rates from 0 to 0.5 (e.g. ber=1e-3,drop=1e-4,seed=7)\n", arg, why);
    return -1;
}

/* splitmix64: the noise's random numbers, one stream each way */
static uint64_t ser_rand(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static int ser_chance(uint64_t *s, double p)
{
    return p > 0 && (double)(ser_rand(s) >> 11) * (1.0 / 9007199254740992.0) < p;
}

/* Noise on n bytes in place; returns the bytes left (drops removed). */
static size_t ser_noise(struct ser *s, uint64_t *rng, uint8_t *b, size_t n)
{
    if (!s->cfg.noise)
        return n;
    size_t o = 0;
    for (size_t i = 0; i < n; i++) {
        uint8_t c = b[i];
        if (ser_chance(rng, s->cfg.drop))
            continue;
        for (int k = 0; k < 8; k++)
            if (ser_chance(rng, s->cfg.ber))
                c ^= (uint8_t)(1u << k);
        b[o++] = c;
    }
    return o;
}

/* ---- the display's notices (machine thread) ------------------------------ */

static void ser_ev_push(struct ser *s, int type, uint32_t arg)
{
    if (s->nev == SER_EVQ) {
        memmove(s->ev, s->ev + 1, sizeof s->ev[0] * (SER_EVQ - 1));
        s->nev--;
    }
    s->ev[s->nev].type = type;
    s->ev[s->nev].arg = arg;
    s->nev++;
}

static void ser_on_line(void *ctx, int y)
{
    struct ser *s = ctx;
    if (y < 0 || y >= PROTO_H)
        return;
    const uint8_t *src = s->frame + (size_t)y * DPY_STRIDE;
    pthread_mutex_lock(&s->mu);
    memcpy(s->fb + (size_t)y * PROTO_LINE_BYTES, src, PROTO_LINE_BYTES);
    s->dirty[y] = 1;
    pthread_mutex_unlock(&s->mu);
}

static void ser_on_begin(void *ctx, unsigned n)
{
    struct ser *s = ctx;
    pthread_mutex_lock(&s->mu);
    ser_ev_push(s, PROTO_FRAME_BEGIN, n);
    pthread_mutex_unlock(&s->mu);
}

static void ser_on_end(void *ctx, unsigned n, int complete)
{
    struct ser *s = ctx;
    (void)complete; /* an incomplete frame still ends; HALT's code says why */
    pthread_mutex_lock(&s->mu);
    ser_ev_push(s, PROTO_FRAME_END, n);
    pthread_mutex_unlock(&s->mu);
}

/* proto_tx reads rows from our copy (link thread) */
static void ser_read_line(void *ctx, int y, uint8_t *rgb)
{
    struct ser *s = ctx;
    pthread_mutex_lock(&s->mu);
    memcpy(rgb, s->fb + (size_t)y * PROTO_LINE_BYTES, PROTO_LINE_BYTES);
    pthread_mutex_unlock(&s->mu);
}

/* ---- the link thread -------------------------------------------------------- */

static void ser_fail(struct ser *s, const char *fmt, const char *a)
{
    snprintf(s->msg, sizeof s->msg, fmt, a);
    s->rc = 4;
    s->done = 1;
}

/* Move the machine's notices into the protocol. */
static int ser_collect(struct ser *s)
{
    uint8_t dirty[PROTO_H];
    struct ser_ev ev[SER_EVQ];
    int nev, halted, code, stop;
    pthread_mutex_lock(&s->mu);
    memcpy(dirty, s->dirty, sizeof dirty);
    memset(s->dirty, 0, sizeof s->dirty);
    nev = s->nev;
    memcpy(ev, s->ev, sizeof ev[0] * (size_t)nev);
    s->nev = 0;
    halted = s->halted;
    code = s->halt_code;
    stop = s->stop;
    pthread_mutex_unlock(&s->mu);
    for (int y = 0; y < PROTO_H; y++)
        if (dirty[y])
            proto_tx_touch(s->tx, y);
    for (int i = 0; i < nev; i++) {
        if (ev[i].type == PROTO_FRAME_BEGIN) {
            proto_tx_frame_begin(s->tx, ev[i].arg);
        } else {
            proto_tx_frame_end(s->tx, ev[i].arg);
            s->frames_sent++;
        }
    }
    if (halted && !s->told) {
        proto_tx_halt(s->tx, code);
        s->told = 1;
    }
    return stop;
}

/* The host went away (EOF, goodbye, silence). */
static void ser_host_gone(struct ser *s, uint64_t now, const char *why)
{
    int halted = s->told;
    if (s->attached)
        fprintf(stderr, "senko-emu: link: host %s%s\n", why,
                s->host_final ? " holding the final frame" : "");
    s->attached = 0;
    if (s->host_final && halted) {
        s->done = 1;
        s->rc = 0;
        return;
    }
    if (!xp_listening(s->x)) {
        /* stdio, tty: the line is over; the machine has nobody to serve */
        s->done = 1;
        s->rc = 0;
        return;
    }
    xp_drop(s->x);
    proto_tx_reset(s->tx, now);
    s->gone_at = now;
    s->host_final = 0;
    s->npend = s->nin = 0;
    s->t_idle = now;
}

static void ser_credit(struct ser *s, uint64_t now)
{
    if (s->cfg.baud <= 0)
        return;
    double add = (double)(now - s->t_credit) * (double)s->cfg.baud / 10000.0;
    double cap = (double)s->cfg.baud / 10.0 / 50.0 + 16; /* 20 ms of line */
    s->t_credit = now;
    s->credit_down += add;
    s->credit_up += add;
    if (s->credit_down > cap)
        s->credit_down = cap;
    if (s->credit_up > cap)
        s->credit_up = cap;
}

static size_t ser_allow(struct ser *s, double *credit, size_t want)
{
    if (s->cfg.baud <= 0)
        return want;
    size_t k = *credit < 1 ? 0 : (size_t)*credit;
    return k < want ? k : want;
}

static void ser_step(struct ser *s)
{
    uint64_t now = ser_now_ms();
    int stop = ser_collect(s);
    (void)stop;
    ser_credit(s, now);

    /* attach */
    if (!xp_connected(s->x) && s->attached) {
        ser_host_gone(s, now, "went away");
        if (s->done)
            return;
    }
    if (!xp_connected(s->x)) {
        if (now - s->gone_at < 20) {
            struct timespec ts = { 0, SER_STEP_MS * 1000000L };
            nanosleep(&ts, NULL);
            return;
        }
        int a = xp_accept(s->x, xp_listening(s->x) ? SER_STEP_MS : 0);
        if (a < 0 && !xp_listening(s->x)) {
            ser_host_gone(s, now, "went away");
            return;
        }
        if (a < 0) {
            ser_fail(s, "link: %s", xp_error(s->x));
            return;
        }
        if (a == 0)
            return;
        proto_tx_reset(s->tx, now);
        s->npend = s->nin = 0;
    }

    /* receive: noise, then line time */
    if (s->nin < sizeof s->inq) {
        long r = xp_read(s->x, s->inq + s->nin, sizeof s->inq - s->nin, s->npend ? 0 : 1);
        if (r == XP_EOF) {
            ser_host_gone(s, now, "went away");
            return;
        }
        if (r == XP_ERR) {
            ser_fail(s, "link: %s", xp_error(s->x));
            return;
        }
        if (r > 0)
            s->nin += ser_noise(s, &s->rng_up, s->inq + s->nin, (size_t)r);
    }
    size_t k = ser_allow(s, &s->credit_up, s->nin);
    if (k) {
        proto_tx_feed(s->tx, s->inq, k, now);
        memmove(s->inq, s->inq + k, s->nin - k);
        s->nin -= k;
        if (s->cfg.baud > 0)
            s->credit_up -= (double)k;
    }
    switch (proto_tx_state(s->tx)) {
    case PROTO_TX_GARBAGE:
        ser_fail(s, "link: %s", proto_tx_error(s->tx));
        return;
    case PROTO_TX_BYE:
        if (proto_tx_final_bye(s->tx) && s->told)
            s->host_final = 1;
        ser_host_gone(s, now, "said goodbye");
        return;
    case PROTO_TX_LOST:
        ser_host_gone(s, now, "fell silent");
        return;
    case PROTO_TX_ACTIVE:
        if (!s->attached) {
            s->attached = 1;
            fprintf(stderr, "senko-emu: link: host attached\n");
        }
        s->t_idle = now;
        if (s->told && proto_tx_synced(s->tx))
            s->host_final = 1;
        break;
    default:
        break;
    }

    /* send: line time, then noise */
    for (int rounds = 0; rounds < 64; rounds++) {
        if (!s->npend) {
            size_t want = ser_allow(s, &s->credit_down, sizeof s->pend);
            if (!want)
                break;
            size_t n = proto_tx_poll(s->tx, now, s->pend, want);
            if (!n)
                break;
            if (s->cfg.baud > 0)
                s->credit_down -= (double)n;
            s->npend = ser_noise(s, &s->rng_down, s->pend, n);
        }
        if (!s->npend)
            continue;
        long w = xp_write(s->x, s->pend, s->npend, 0);
        if (w == XP_EOF) {
            ser_host_gone(s, now, "went away");
            return;
        }
        if (w == XP_ERR) {
            ser_fail(s, "link: %s", xp_error(s->x));
            return;
        }
        if (w == 0)
            break; /* the host is not reading: later */
        memmove(s->pend, s->pend + w, s->npend - (size_t)w);
        s->npend -= (size_t)w;
        if (s->npend)
            break;
    }
}

static void *ser_thread(void *arg)
{
    struct ser *s = arg;
    s->t_idle = s->t_credit = ser_now_ms();
    while (!s->done) {
        ser_step(s);
        uint64_t now = ser_now_ms();
        pthread_mutex_lock(&s->mu);
        int halted = s->halted, stop = s->stop;
        pthread_mutex_unlock(&s->mu);
        if (stop)
            break;
        if (s->rc == 4 && !halted) {
            /* the firmware is still running and will never be seen: stop now */
            fprintf(stderr, "senko-emu: %s\n", s->msg);
            fflush(stderr);
            xp_close(s->x);
            _exit(4);
        }
        if (s->done)
            break;
        if (halted && s->timeout_ms && !s->attached && now - s->t_idle >= s->timeout_ms) {
            char t[32];
            snprintf(t, sizeof t, "%" PRIu64, s->timeout_ms / 1000);
            ser_fail(s, "link: no host attached within %s s after the run "
                        "(--link-timeout SECONDS, 0 = wait for ever)", t);
            break;
        }
        if (halted && s->m->exit_code != 0 && !s->attached && now - s->t_idle >= 2000) {
            s->done = 1; /* a failed run: nobody to tell */
            break;
        }
    }
    return NULL;
}

/* ---- the device's life ---------------------------------------------------------- */

static const struct mach_reg ser_regs[] = {
    MREG(struct ser, "BAUD", cfg.baud, MREG_RO),
    MREG_END};

/* After the firmware halted: serve until a host holds the final frame and
 * has gone away (or the link failed).  Returns the exit code: 0, or 4. */
static int ser_finish(struct machine *m, void *st)
{
    struct ser *s = st;
    if (!s->th_started)
        return 4; /* serial_open failed */
    pthread_mutex_lock(&s->mu);
    if (!s->halted) {
        s->halted = 1;
        s->halt_code = m->exit_code;
    }
    pthread_mutex_unlock(&s->mu);
    pthread_join(s->th, NULL);
    s->th_started = 0;
    struct proto_stats st_;
    proto_tx_stats(s->tx, &st_);
    if (s->rc)
        fprintf(stderr, "senko-emu: %s\n", s->msg);
    fprintf(stderr, "senko-emu: link: %" PRIu64 " bytes sent (%" PRIu64 " packets, %" PRIu64
                    " resent), %" PRIu64 " received; rows: %" PRIu64 " pixel bytes in %" PRIu64
                    " bytes of LINE packets\n",
            st_.bytes_out, st_.pkts_out, st_.retransmits, st_.bytes_in, st_.line_raw,
            st_.line_code);
    return s->rc;
}

/* Close the link and free it (also after a serial_open that failed half-way). */
static void ser_close(struct machine *m, void *st)
{
    struct ser *s = st;
    (void)m;
    if (s->th_started) {
        pthread_mutex_lock(&s->mu);
        s->stop = 1;
        pthread_mutex_unlock(&s->mu);
        pthread_join(s->th, NULL);
        s->th_started = 0;
    }
    xp_close(s->x);
    s->x = NULL;
    proto_tx_free(s->tx);
    s->tx = NULL;
    if (s->mu_ready)
        pthread_mutex_destroy(&s->mu);
    s->mu_ready = 0;
}

const struct mach_dev dev_serial = {
    .name = "SER", .regs = ser_regs, .size = sizeof(struct ser), .finish = ser_finish,
    .close = ser_close,
};

int serial_open(struct machine *m, const struct serial_cfg *cfg)
{
    char err[300];
    if (!cfg->spec)
        return 0;
    struct ser *s = mach_add_device(m, &dev_serial, err, sizeof err);
    if (!s) {
        fprintf(stderr, "senko-emu: link: %s\n", err);
        return -1;
    }
    s->m = m;
    s->frame = dpy_frame(m);
    s->cfg = *cfg;
    snprintf(s->spec, sizeof s->spec, "%s", cfg->spec);
    s->cfg.spec = s->spec;
    s->rng_down = (uint64_t)cfg->seed * 2 + 0x5EC0;
    s->rng_up = (uint64_t)cfg->seed * 2 + 0x5EC1;
    const char *t = getenv("SENKO_LINK_TIMEOUT");
    s->timeout_ms = (uint64_t)SER_TIMEOUT_DEFAULT * 1000;
    if (t && *t) {
        char *end;
        long v = strtol(t, &end, 10);
        if (*end || v < 0) {
            fprintf(stderr, "senko-emu: SENKO_LINK_TIMEOUT=%s: expected whole seconds\n", t);
            return -1;
        }
        s->timeout_ms = (uint64_t)v * 1000;
    }
    if (cfg->timeout_s >= 0)
        s->timeout_ms = (uint64_t)cfg->timeout_s * 1000;
    const char *fec = getenv("SENKO_LINK_FEC");
    int fec_max = proto_fec_env(fec);
    if (fec_max < -1) {
        fprintf(stderr, "senko-emu: SENKO_LINK_FEC=%s: expected off, 1, 2 or 3\n", fec);
        return -1;
    }
    pthread_mutex_init(&s->mu, NULL);
    s->mu_ready = 1;
    memcpy(s->fb, s->frame, PROTO_FRAME_BYTES);
    struct proto_tx_cfg tc;
    memset(&tc, 0, sizeof tc);
    tc.read_line = ser_read_line;
    tc.ctx = s;
    tc.fec_max = fec_max;
    if (cfg->baud > 0) { /* a packet should take at most ~1/4 s of line time */
        long mtu = cfg->baud / 40;
        tc.mtu = (int)(mtu < 64 ? 64 : mtu > 1024 ? 1024 : mtu);
    }
    s->tx = proto_tx_new(&tc);
    s->x = s->tx ? xp_serve(s->spec, err, sizeof err) : NULL;
    if (!s->x) {
        fprintf(stderr, "senko-emu: --link %s\n", s->tx ? err : "out of memory");
        return -1;
    }
    if (xp_serving(s->x))
        fprintf(stderr, "senko-emu: link: %s\n", xp_serving(s->x));
    struct dpy_listener l = { s, ser_on_line, ser_on_begin, ser_on_end };
    if (dpy_listen(m, &l) != 0) {
        fprintf(stderr, "senko-emu: link: the display has no room for another observer\n");
        return -1;
    }
    if (pthread_create(&s->th, NULL, ser_thread, s) != 0) {
        fprintf(stderr, "senko-emu: link: cannot start the link thread\n");
        return -1;
    }
    s->th_started = 1;
    return 0;
}
