/*
 * senko-host.c -- the display simulator: attaches to a machine's link (or
 * starts the machine on its own stdio), mirrors its frame memory through the
 * protocol receiver (proto.h), and hands scan lines and verified frames to
 * the sinks (sink.h): picture files, the live window, the progress line.
 *
 * Invariants:
 *  - A picture is written only at a FRAME_END whose CRC-32 matched the
 *    mirror (sink_png.c writes nothing else), so a failed run leaves no
 *    picture, and a garbage link fails (exit 4) before any is written.
 *  - Every wait is bounded: reads wait at most proto_rx_wait_ms (<= 1 s, and
 *    <= 16 ms with a window); the receiver's silence and garbage limits end a
 *    dead or mad link; attaching and re-attaching have deadlines.
 *  - Exit codes (SPEC.md): 0 done, 1 usage, 4 link failure.
 */
#include <errno.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <sys/stat.h>

#include "proto.h"
#include "sink.h"
#include "xport.h"
#include "xport_spec.h"

#define HOST_EXIT_OK 0
#define HOST_EXIT_USAGE 1
#define HOST_EXIT_LINK 4
#define HOST_MAX_SINKS 4
#define HOST_ATTACH_MS 10000      /* default: keep trying to attach this long */
#define HOST_REATTACH_MS 10000    /* link lost: re-attach within this of the last
                                     valid machine packet */
#define HOST_BACKOFF_MIN_MS 50    /* between attempts: doubling from this ... */
#define HOST_BACKOFF_MAX_MS 1000  /* ... to this */

static const char host_usage[] =
"usage: senko-host [options] --link SPEC\n"
"       senko-host [options] -- COMMAND [ARGS...]\n"
"\n"
"The display simulator: receives the frame memory of a senko machine over its\n"
"serial link, checks every frame against the machine's CRC-32, and shows it.\n"
"\n"
"  --link SPEC      attach to a machine serving SPEC:\n"
"                     pty:PATH          the pty the machine printed\n"
"                     tcp:ADDR:PORT     e.g. tcp:127.0.0.1:5000\n"
"                     unix:PATH         a unix stream socket\n"
"                     tty:PATH[@BAUD]   a real serial port (default 115200)\n"
"                     usb[:VID:PID[:SERIAL]]  libusb bulk endpoints (default\n"
"                                       1209:0001; docs/usb.md has the udev rule)\n"
"  -- COMMAND ...   start the machine yourself, with the link on its stdin and\n"
"                   stdout (its stderr passes through), e.g.\n"
"                     senko-host -o out.png -- build/senko-emu s.scn --link stdio\n"
"  -o FILE          write the picture to FILE (.png or .ppm).  A file appears\n"
"                   only whole, only for a frame whose CRC-32 matched the\n"
"                   machine's, and (without --frames) only once the machine\n"
"                   declares it final.  With --frames, a %d in FILE (or %04d)\n"
"                   writes every verified frame to its own file, numbered by\n"
"                   the machine's frame number; without %d the file holds the\n"
"                   last one.\n"
"  --frames N       stop after N verified frames.  Without it, stop after the\n"
"                   first verified frame the machine declares final (it halted\n"
"                   with code 0); a machine that halts with an error code, or\n"
"                   without drawing a frame, is a failure (exit 4, no picture).\n"
"  --window         a live SDL2 window, scan lines drawn as they arrive; it\n"
"                   stays up after the last frame until closed (q, Esc)\n"
"  --hold SECONDS   with --window: close it that long after the last frame\n"
"  --timeout SECONDS  give up when the machine says nothing valid that long\n"
"                   (default 20); also bounds attaching (default 10)\n"
"  --stats FILE     link figures as JSON to FILE (- = stdout); a FILE that\n"
"                   cannot be written is a usage error (exit 1)\n"
"  --progress       draw the progress line even when stderr is not a terminal\n"
"  -q, --quiet      no progress line\n"
"  -v, --verbose    say what the link does (attach, resyncs, totals)\n"
"  -h, --help       this text\n"
"\n"
"The progress line (stderr, only on a terminal) shows the frame, rows received,\n"
"bytes/s, retransmits (asked for by NAK), bad packets and an ETA.  If a tcp/unix/pty/usb link drops\n"
"mid-frame, senko-host re-attaches and receives the whole frame again, for up to\n"
"10 s after the last valid packet from the machine, waiting 50 ms doubling to 1 s\n"
"between attempts; a peer that closes every connection before a valid packet,\n"
"or sends back our own packets, is not a machine (exit 4).\n"
"\n"
"Exit codes: 0 done, 1 usage, 4 link failure (garbage on the line, the machine\n"
"gone or silent, a checksum that never matched, a picture that could not be\n"
"written).\n";

struct host {
    /* options */
    const char *link, *out, *stats_path;
    char **cmd;
    int window, hold_ms, frames_wanted, silence_ms, progress, quiet, verbose;
    int fec_max;           /* SENKO_LINK_FEC (proto_fec_env) */
    /* the link */
    struct xport *x;
    struct proto_rx *rx;
    struct sink *sinks[HOST_MAX_SINKS], *png;
    int nsinks;
    /* the run */
    uint64_t t0;
    uint32_t frames_done;
    int verified;          /* the current frame's FRAME_END matched */
    uint32_t verified_frame;   /* ...its number */
    int frame_open;        /* a frame began and has not verified */
    int done, failed, quit;
    char why[512];
    uint64_t first_frame_ms, first_frame_bytes;
    struct proto_stats acc;   /* totals of earlier sessions (re-attach) */
    unsigned sessions;
    /* attaching */
    uint64_t last_valid_ms;   /* the last valid machine packet (or the start) */
    uint64_t sess_pkts;       /* valid machine packets in this connection */
    unsigned backoff_ms;      /* wait before the next attempt (0: none yet) */
    unsigned connects;        /* connections made */
    unsigned empty_closes;    /* ... that closed before one valid packet */
};

static volatile sig_atomic_t host_signalled;

static void host_on_signal(int sig)
{
    host_signalled = sig;
}

static uint64_t host_now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000u + (uint64_t)ts.tv_nsec / 1000000u;
}

static void host_fail(struct host *h, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void host_fail(struct host *h, const char *fmt, ...)
{
    if (h->failed)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(h->why, sizeof h->why, fmt, ap);
    va_end(ap);
    h->failed = 1;
}

static void host_note(const struct host *h, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void host_note(const struct host *h, const char *fmt, ...)
{
    if (!h->verbose)
        return;
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "\rsenko-host: ");
    vfprintf(stderr, fmt, ap);
    fprintf(stderr, "\033[K\n");
    va_end(ap);
}

/* ---- the receiver's callbacks -------------------------------------------- */

static void host_out(void *ctx, const uint8_t *bytes, size_t n)
{
    struct host *h = ctx;
    if (!h->x)
        return;
    /* a failure here shows up on the next read (EOF or error) */
    (void)xp_write(h->x, bytes, n, 1000);
}

static void host_stats(const struct host *h, struct proto_stats *st)
{
    memset(st, 0, sizeof *st);
    if (h->rx)
        proto_rx_stats(h->rx, st);
    st->bytes_in += h->acc.bytes_in;
    st->bytes_out += h->acc.bytes_out;
    st->pkts_in += h->acc.pkts_in;
    st->pkts_bad += h->acc.pkts_bad;
    st->pkts_out += h->acc.pkts_out;
    st->retransmits += h->acc.retransmits;
    st->naks += h->acc.naks;
    st->timeouts += h->acc.timeouts;
    st->line_raw += h->acc.line_raw;
    st->line_code += h->acc.line_code;
}

static void host_counts(void *ctx, struct prog_counts *c)
{
    struct proto_stats st;
    host_stats(ctx, &st);
    c->bytes_in = st.bytes_in;
    /* the receiver cannot count the machine's resends; each NAK it sent
     * asked for one (or more) */
    c->retransmits = st.retransmits ? st.retransmits : st.naks;
    c->bad = st.pkts_bad;
}

static void host_begin(struct host *h, uint32_t frame)
{
    h->verified = 0;
    h->frame_open = 1;
    for (int i = 0; i < h->nsinks; i++)
        if (h->sinks[i]->frame_begin)
            h->sinks[i]->frame_begin(h->sinks[i], frame);
}

static void host_write(struct host *h, uint32_t frame, const uint8_t *fb)
{
    if (h->png && h->png->frame_end(h->png, frame, fb) < 0)
        host_fail(h, "could not write frame %u", (unsigned)frame);
}

static void host_event(void *ctx, const struct proto_event *ev)
{
    struct host *h = ctx;
    const uint8_t *fb = proto_rx_fb(h->rx);
    switch (ev->type) {
    case PROTO_EV_ATTACHED:
        host_note(h, "attached: the machine is on frame %u (state %d); receiving the whole frame memory",
                  (unsigned)ev->frame, ev->state);
        host_begin(h, ev->frame);
        /* no frame begun yet: nothing to wait for until FRAME_BEGIN */
        h->frame_open = ev->state != PROTO_STATE_IDLE;
        break;
    case PROTO_EV_FRAME_BEGIN:
        host_begin(h, ev->frame);
        break;
    case PROTO_EV_LINE:
        for (int i = 0; i < h->nsinks; i++)
            if (h->sinks[i]->line)
                h->sinks[i]->line(h->sinks[i], ev->y, ev->x0, ev->n, fb);
        break;
    case PROTO_EV_FRAME_END:
        if (!ev->ok) {
            host_note(h, "frame %u did not match its checksum %08x; resyncing",
                      (unsigned)ev->frame, (unsigned)ev->crc);
            break;
        }
        if (ev->frame == 0) {
            /* the machine never began a frame (e.g. its scene was rejected):
             * an empty frame memory is not a picture */
            host_note(h, "the machine ended frame 0 (no frame was drawn)");
            break;
        }
        h->verified = 1;
        h->frame_open = 0;
        h->frames_done++;
        h->verified_frame = ev->frame;
        if (h->frames_done == 1) {
            struct proto_stats st;
            host_stats(h, &st);
            h->first_frame_ms = host_now_ms() - h->t0;
            h->first_frame_bytes = st.bytes_in;
        }
        host_note(h, "frame %u verified (crc %08x)", (unsigned)ev->frame, (unsigned)ev->crc);
        for (int i = 0; i < h->nsinks; i++)
            if (h->sinks[i] != h->png && h->sinks[i]->frame_end)
                h->sinks[i]->frame_end(h->sinks[i], ev->frame, fb);
        /* With --frames, every verified frame is a result; without, only the
         * one the machine declares final (HALT, code 0) is written. */
        if (h->frames_wanted) {
            host_write(h, ev->frame, fb);
            if (h->frames_done >= (uint32_t)h->frames_wanted)
                h->done = 1;
        }
        break;
    case PROTO_EV_HALT:
        host_note(h, "the machine halted (code %d)", ev->code);
        if (ev->code != 0 && !h->done) {
            host_fail(h, "the machine halted with code %d (its run failed; see its messages)",
                      ev->code);
        } else if (h->verified) {
            if (!h->frames_wanted) {
                host_write(h, h->verified_frame, fb);
                h->done = 1;
            } else if (h->frames_done < (uint32_t)h->frames_wanted) {
                host_fail(h, "the machine halted after %u verified frame%s; --frames %d asked for more",
                          (unsigned)h->frames_done, h->frames_done == 1 ? "" : "s", h->frames_wanted);
            }
        } else if (!h->frame_open) {
            host_fail(h, "the machine halted (code %d) without a complete frame", ev->code);
        }
        /* else: a resync of a frame that failed its checksum is under way */
        break;
    case PROTO_EV_ERROR:
        host_fail(h, "link failure: %s", ev->msg ? ev->msg : "protocol error");
        break;
    case PROTO_EV_TIMEOUT:
        host_fail(h, "link failure: %s", ev->msg ? ev->msg : "the machine fell silent");
        break;
    default:
        break;
    }
}

/* ---- the link ---------------------------------------------------------------- */

/* Sleep ms, waking for signals. */
static void host_nap(unsigned ms)
{
    while (ms && !host_signalled) {
        unsigned k = ms < 50 ? ms : 50;
        usleep(k * 1000u);
        ms -= k;
    }
}

/* Attach before the absolute time `deadline`, retrying with a back-off that
 * doubles from HOST_BACKOFF_MIN_MS to HOST_BACKOFF_MAX_MS (the machine may
 * not be serving yet, the device may be re-enumerating; a peer that takes
 * the connection and closes it at once must not be hammered).  The back-off
 * starts again only after a valid machine packet.  0, or -1 with h->why set. */
static int host_attach(struct host *h, uint64_t deadline)
{
    char err[320] = "";
    for (;;) {
        uint64_t now = host_now_ms();
        if (h->backoff_ms) {
            if (now + h->backoff_ms >= deadline || host_signalled)
                break;
            host_nap(h->backoff_ms);
            now = host_now_ms();
        }
        h->backoff_ms = !h->backoff_ms ? HOST_BACKOFF_MIN_MS
                        : h->backoff_ms * 2 > HOST_BACKOFF_MAX_MS ? HOST_BACKOFF_MAX_MS
                                                                  : h->backoff_ms * 2;
        uint64_t left = deadline > now ? deadline - now : 1;
        h->x = xp_attach(h->link, left < 2000 ? (int)left : 2000, err, sizeof err);
        if (h->x) {
            h->connects++;
            h->sess_pkts = 0;
            return 0;
        }
        if (host_signalled || host_now_ms() >= deadline)
            break;
    }
    host_fail(h, "%s", err[0] ? err : "cannot attach");
    return -1;
}

static int host_new_rx(struct host *h)
{
    struct proto_rx_cfg cfg;
    memset(&cfg, 0, sizeof cfg);
    cfg.out = host_out;
    cfg.ev = host_event;
    cfg.ctx = h;
    cfg.silence_ms = h->silence_ms;
    cfg.fec_max = h->fec_max;
    h->rx = proto_rx_new(&cfg);
    if (!h->rx) {
        host_fail(h, "out of memory");
        return -1;
    }
    h->sessions++;
    proto_rx_start(h->rx, host_now_ms());
    return 0;
}

static void host_end_session(struct host *h, int bye)
{
    if (h->rx) {
        if (bye)
            proto_rx_bye(h->rx, bye > 0 ? PROTO_BYE_DONE : PROTO_BYE_QUIT, host_now_ms());
        struct proto_stats st;
        proto_rx_stats(h->rx, &st);
        h->acc.bytes_in += st.bytes_in;
        h->acc.bytes_out += st.bytes_out;
        h->acc.pkts_in += st.pkts_in;
        h->acc.pkts_bad += st.pkts_bad;
        h->acc.pkts_out += st.pkts_out;
        h->acc.retransmits += st.retransmits;
        h->acc.naks += st.naks;
        h->acc.timeouts += st.timeouts;
        h->acc.line_raw += st.line_raw;
        h->acc.line_code += st.line_code;
        proto_rx_free(h->rx);          /* its counts now live in h->acc */
        h->rx = NULL;
    }
}

/* The link went away (EOF or error) before we were done. */
static void host_lost(struct host *h, long rc)
{
    const char *msg = xp_error(h->x);
    if (h->cmd) {
        int code = xp_child_status(h->x, 2000);
        if (code > 0)
            host_fail(h, "link failure: the machine exited with status %d before the frame was complete", code);
        else if (code == 0)
            host_fail(h, "link failure: the machine exited before the frame was complete");
        else
            host_fail(h, "link failure: %s", rc == XP_EOF ? "the machine closed its link" : msg);
        return;
    }
    /* an attached link: re-attach and receive the whole frame again, for as
     * long as the machine was heard from lately */
    int empty = h->sess_pkts == 0;
    if (empty)
        h->empty_closes++;
    if (!empty || h->verbose)
        fprintf(stderr, "\rsenko-host: link lost%s (%s); re-attaching to %s\033[K\n",
                empty ? " before a valid packet" : " mid-frame",
                msg && msg[0] ? msg : "closed by the machine", h->link);
    host_end_session(h, 0);
    xp_close(h->x);
    h->x = NULL;
    if (host_attach(h, h->last_valid_ms + HOST_REATTACH_MS) < 0) {
        char why[sizeof h->why];
        snprintf(why, sizeof why, "%s", h->why);
        h->failed = 0;
        if (empty && h->empty_closes == h->connects)
            host_fail(h, "link failure: %s accepted %u connection%s and closed %s before sending "
                      "one valid packet, for %u s; the peer closes every connection and may not "
                      "be a senko machine", h->link, h->connects, h->connects == 1 ? "" : "s",
                      h->connects == 1 ? "it" : "each", HOST_REATTACH_MS / 1000);
        else
            host_fail(h, "link failure: lost mid-frame and could not re-attach within %u s of "
                      "the last valid packet: %s", HOST_REATTACH_MS / 1000, why);
        return;
    }
    host_new_rx(h);
}

static void host_run(struct host *h)
{
    static uint8_t buf[65536];
    while (!h->done && !h->failed) {
        if (host_signalled) {
            host_fail(h, "interrupted (signal %d)", (int)host_signalled);
            h->quit = 1;
            break;
        }
        uint64_t now = host_now_ms();
        int wait = proto_rx_wait_ms(h->rx, now);
        if (h->window && wait > 16)
            wait = 16;
        if (wait > 100)
            wait = 100;        /* progress and signals stay responsive */
        long n = xp_read(h->x, buf, sizeof buf, wait);
        now = host_now_ms();
        if (n > 0) {
            proto_rx_feed(h->rx, buf, (size_t)n, now);
            struct proto_stats st;
            proto_rx_stats(h->rx, &st);
            if (st.pkts_in != h->sess_pkts) { /* the machine is there */
                h->sess_pkts = st.pkts_in;
                h->last_valid_ms = now;
                h->backoff_ms = 0;
            }
        } else if (n < 0) {
            if (!h->done && !h->failed)
                host_lost(h, n);
            continue;
        }
        proto_rx_tick(h->rx, now);
        for (int i = 0; i < h->nsinks; i++)
            if (h->sinks[i]->poll && h->sinks[i]->poll(h->sinks[i])) {
                h->quit = 1;
                host_fail(h, "the window was closed before the frame was complete");
            }
    }
}

/* ---- statistics -------------------------------------------------------------- */

/* Whether --stats FILE can be written, checked before the run (so an
 * unwritable path is a usage error at once, not a lost result): an existing
 * file we may write, or a new name in a directory we may write.  0, or -1
 * with the reason in err. */
static int host_stats_writable(const char *path, char *err, size_t errlen)
{
    struct stat st;
    if (strcmp(path, "-") == 0)
        return 0;
    if (stat(path, &st) == 0) {
        if (S_ISDIR(st.st_mode)) {
            snprintf(err, errlen, "--stats %s: is a directory", path);
            return -1;
        }
        if (access(path, W_OK) != 0)
            goto fail;
        return 0;
    }
    if (errno != ENOENT)
        goto fail;
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    if (!slash)
        snprintf(dir, sizeof dir, ".");
    else if (slash == dir)
        dir[1] = 0;
    else
        *slash = 0;
    if (stat(dir, &st) != 0)
        goto fail;
    if (!S_ISDIR(st.st_mode)) {
        errno = ENOTDIR;
        goto fail;
    }
    if (access(dir, W_OK | X_OK) != 0)
        goto fail;
    return 0;
fail:
    snprintf(err, errlen, "--stats %s: cannot write: %s", path, strerror(errno));
    return -1;
}

/* 0, or -1 after a message when FILE could not be written. */
static int host_write_stats(const struct host *h)
{
    if (!h->stats_path)
        return 0;
    FILE *f = strcmp(h->stats_path, "-") == 0 ? stdout : fopen(h->stats_path, "w");
    if (!f) {
        fprintf(stderr, "senko-host: --stats %s: cannot write: %s\n", h->stats_path, strerror(errno));
        return -1;
    }
    struct proto_stats st;
    host_stats(h, &st);
    fprintf(f, "{\n  \"ok\": %s,\n  \"frames\": %u,\n  \"sessions\": %u,\n  \"connects\": %u,\n"
            "  \"elapsed_ms\": %llu,\n"
            "  \"first_frame_ms\": %llu,\n  \"first_frame_bytes_in\": %llu,\n"
            "  \"bytes_in\": %llu,\n  \"bytes_out\": %llu,\n  \"pkts_in\": %llu,\n"
            "  \"pkts_bad\": %llu,\n  \"retransmits\": %llu,\n  \"naks\": %llu,\n"
            "  \"timeouts\": %llu,\n  \"line_raw\": %llu,\n  \"line_code\": %llu\n}\n",
            h->done && !h->failed ? "true" : "false", (unsigned)h->frames_done, h->sessions,
            h->connects,
            (unsigned long long)(host_now_ms() - h->t0),
            (unsigned long long)h->first_frame_ms, (unsigned long long)h->first_frame_bytes,
            (unsigned long long)st.bytes_in, (unsigned long long)st.bytes_out,
            (unsigned long long)st.pkts_in, (unsigned long long)st.pkts_bad,
            (unsigned long long)st.retransmits, (unsigned long long)st.naks,
            (unsigned long long)st.timeouts, (unsigned long long)st.line_raw,
            (unsigned long long)st.line_code);
    int bad = ferror(f);
    if (f != stdout)
        bad |= fclose(f) != 0;
    else
        bad |= fflush(f) != 0;
    if (bad) {
        fprintf(stderr, "senko-host: --stats %s: cannot write: %s\n", h->stats_path,
                errno ? strerror(errno) : "write error");
        return -1;
    }
    return 0;
}

/* ---- the command line ---------------------------------------------------------- */

static int host_usage_error(const char *fmt, const char *arg)
{
    fprintf(stderr, "senko-host: ");
    fprintf(stderr, fmt, arg);
    fprintf(stderr, "\n(senko-host --help for usage)\n");
    return HOST_EXIT_USAGE;
}

static int host_number(const char *s, long lo, long hi, long *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (errno || end == s || *end || v < lo || v > hi)
        return -1;
    *out = v;
    return 0;
}

static int host_parse(struct host *h, int argc, char **argv)
{
    h->hold_ms = -1;
    h->silence_ms = 20000;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        long n;
        if (strcmp(a, "--") == 0) {
            if (i + 1 >= argc)
                return host_usage_error("%s: a command must follow", a);
            h->cmd = argv + i + 1;
            break;
        } else if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            fputs(host_usage, stdout);
            exit(HOST_EXIT_OK);
        } else if (strcmp(a, "--window") == 0) {
            h->window = 1;
        } else if (strcmp(a, "--progress") == 0) {
            h->progress = 1;
        } else if (strcmp(a, "-q") == 0 || strcmp(a, "--quiet") == 0) {
            h->quiet = 1;
        } else if (strcmp(a, "-v") == 0 || strcmp(a, "--verbose") == 0) {
            h->verbose = 1;
        } else if (!v && (strcmp(a, "--link") == 0 || strcmp(a, "-o") == 0 ||
                          strcmp(a, "--frames") == 0 || strcmp(a, "--hold") == 0 ||
                          strcmp(a, "--timeout") == 0 || strcmp(a, "--stats") == 0)) {
            return host_usage_error("%s needs a value", a);
        } else if (strcmp(a, "--link") == 0) {
            h->link = v;
            i++;
        } else if (strcmp(a, "-o") == 0) {
            h->out = v;
            i++;
        } else if (strcmp(a, "--stats") == 0) {
            h->stats_path = v;
            i++;
        } else if (strcmp(a, "--frames") == 0) {
            if (host_number(v, 1, 1000000, &n))
                return host_usage_error("--frames %s: expected a whole number from 1", v);
            h->frames_wanted = (int)n;
            i++;
        } else if (strcmp(a, "--hold") == 0) {
            if (host_number(v, 0, 86400, &n))
                return host_usage_error("--hold %s: expected whole seconds", v);
            h->hold_ms = (int)n * 1000;
            i++;
        } else if (strcmp(a, "--timeout") == 0) {
            if (host_number(v, 1, 86400, &n))
                return host_usage_error("--timeout %s: expected whole seconds from 1", v);
            h->silence_ms = (int)n * 1000;
            i++;
        } else {
            return host_usage_error("unknown option %s", a);
        }
    }
    if (!h->link && !h->cmd)
        return host_usage_error("%s", "say where the machine is: --link SPEC, or -- COMMAND...");
    if (h->link && h->cmd)
        return host_usage_error("%s", "--link and -- COMMAND exclude each other");
    const char *fec = getenv("SENKO_LINK_FEC");
    h->fec_max = proto_fec_env(fec);
    if (h->fec_max < -1)
        return host_usage_error("SENKO_LINK_FEC=%s: expected off, 1, 2 or 3", fec);
    if (h->link) {
        struct xps spec;
        char err[400];
        if (xps_parse(h->link, XPS_ATTACH, &spec, err, sizeof err) < 0)
            return host_usage_error("%s", err);
    }
    return -1;
}

int main(int argc, char **argv)
{
    static struct host hs;
    struct host *h = &hs;
    int rc = host_parse(h, argc, argv);
    if (rc >= 0)
        return rc;

    char err[320];
    if (h->stats_path && host_stats_writable(h->stats_path, err, sizeof err) < 0)
        return host_usage_error("%s", err);
    if (h->out) {
        h->png = sink_png_new(h->out, err, sizeof err);
        if (!h->png)
            return host_usage_error("%s", err);
        h->sinks[h->nsinks++] = h->png;
    }
    if (h->window) {
        struct sink *w = sink_window_new(h->hold_ms, err, sizeof err);
        if (!w) {
            fprintf(stderr, "senko-host: %s\n", err);
            for (int i = 0; i < h->nsinks; i++)
                h->sinks[i]->close(h->sinks[i]);
            return HOST_EXIT_LINK;
        }
        h->sinks[h->nsinks++] = w;
    }
    if (!h->quiet) {
        struct sink *p = sink_progress_new(2, h->progress, host_counts, h);
        if (p)
            h->sinks[h->nsinks++] = p;
    }

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = host_on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);

    h->t0 = host_now_ms();
    if (h->cmd) {
        h->x = xp_spawn(h->cmd, err, sizeof err);
        if (!h->x)
            host_fail(h, "cannot start %s: %s", h->cmd[0], err);
    } else {
        h->last_valid_ms = h->t0;
        host_attach(h, h->t0 + (uint64_t)(h->silence_ms < HOST_ATTACH_MS ? h->silence_ms
                                                                          : HOST_ATTACH_MS));
    }
    if (h->x && host_new_rx(h) == 0)
        host_run(h);

    int ok = h->done && !h->failed;
    host_end_session(h, h->x ? (ok ? 1 : -1) : 0);
    for (int i = 0; i < h->nsinks; i++)
        if (h->sinks[i]->finish)
            h->sinks[i]->finish(h->sinks[i], ok);
    int child = -1;
    if (h->x && h->cmd && ok)
        child = xp_child_status(h->x, 5000);
    else if (h->x && h->cmd && xp_child_status(h->x, 300) < 0)
        xp_child_signal(h->x, SIGTERM); /* a failed run: don't wait on a mad or mute machine */
    xp_close(h->x);
    h->x = NULL;
    if (h->verbose || (ok && child > 0)) {
        struct proto_stats st;
        host_stats(h, &st);
        fprintf(stderr, "senko-host: %u frame%s, %llu bytes in, %llu out, %llu retransmits, "
                "%llu bad packets, %u session%s, %.1f s%s\n",
                (unsigned)h->frames_done, h->frames_done == 1 ? "" : "s",
                (unsigned long long)st.bytes_in, (unsigned long long)st.bytes_out,
                (unsigned long long)st.retransmits, (unsigned long long)st.pkts_bad,
                h->sessions, h->sessions == 1 ? "" : "s",
                (double)(host_now_ms() - h->t0) / 1000.0,
                child > 0 ? " (the machine then exited with a non-zero status)" : "");
    }
    int stats_failed = host_write_stats(h) < 0;
    int none_written = h->png && sink_png_written(h->png) == 0;
    for (int i = 0; i < h->nsinks; i++)
        h->sinks[i]->close(h->sinks[i]);
    if (!ok) {
        fprintf(stderr, "senko-host: %s%s\n", h->why[0] ? h->why : "link failure",
                none_written ? "; no picture written" : "");
        return HOST_EXIT_LINK;
    }
    return stats_failed ? HOST_EXIT_USAGE : HOST_EXIT_OK;
}
