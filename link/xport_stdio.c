/*
 * xport_stdio.c -- the link on standard input/output: the machine serving
 * on fds 0/1 (senko-emu --link stdio), and the host's side of it, which
 * starts the machine with its stdin/stdout on two pipes (xp_spawn).
 * Invariants: fds 0/1 are never made non-blocking (they may be shared with
 * a terminal or a parent); they are polled before each read and written in
 * 512-byte chunks.  The spawned child is always reaped.
 */
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "xport_impl.h"

static void stdio_drop(struct xport *x)
{
    x->fd = x->wfd = -1; /* stdio cannot come back */
}

static void stdio_close(struct xport *x)
{
    free(x);
}

static const struct xport_ops stdio_ops = {
    .name = "stdio", .read = xpi_fd_read, .write = xpi_fd_write, .drop = stdio_drop,
    .close = stdio_close,
};

struct xport *xpi_stdio_serve(char *err, size_t errlen)
{
    struct xport *x = xpi_new(&stdio_ops);
    if (!x) {
        snprintf(err, errlen, "stdio: out of memory");
        return NULL;
    }
    x->fd = 0;
    x->wfd = 1;
    snprintf(x->path, sizeof x->path, "stdio");
    return x;
}

/* ---- the host's side: spawn the machine --------------------------------- */

int xp_child_status(struct xport *x, int timeout_ms)
{
    if (x->child <= 0)
        return x->child_status >= 0 ? x->child_status : -1;
    uint64_t end = xpi_now_ms() + (uint64_t)(timeout_ms < 0 ? 0 : timeout_ms);
    for (;;) {
        int st;
        pid_t r = waitpid(x->child, &st, WNOHANG);
        if (r == x->child) {
            x->child = 0;
            x->child_status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
            return x->child_status;
        }
        if (r < 0 && errno != EINTR) {
            x->child = 0;
            return x->child_status = 255;
        }
        if (timeout_ms >= 0 && xpi_now_ms() >= end)
            return -1;
        xpi_sleep_ms(5);
    }
}

int xp_child_signal(struct xport *x, int sig)
{
    return x->child > 0 ? kill(x->child, sig) : -1;
}

static void spawn_drop(struct xport *x)
{
    if (x->fd >= 0)
        close(x->fd);
    if (x->wfd >= 0)
        close(x->wfd);
    x->fd = x->wfd = -1;
}

static void spawn_close(struct xport *x)
{
    spawn_drop(x); /* the child sees EOF on its stdin */
    if (x->child > 0 && xp_child_status(x, 5000) < 0) {
        kill(x->child, SIGTERM);
        if (xp_child_status(x, 1000) < 0) {
            kill(x->child, SIGKILL);
            xp_child_status(x, -1);
        }
    }
    free(x);
}

static const struct xport_ops spawn_ops = {
    .name = "stdio", .read = xpi_fd_read, .write = xpi_fd_write, .drop = spawn_drop,
    .close = spawn_close,
};

struct xport *xp_spawn(char *const argv[], char *err, size_t errlen)
{
    int in[2], out[2], ex[2];
    if (!argv || !argv[0]) {
        snprintf(err, errlen, "stdio: no machine to start");
        return NULL;
    }
    if (pipe2(in, O_CLOEXEC) < 0 || pipe2(out, O_CLOEXEC) < 0 || pipe2(ex, O_CLOEXEC) < 0) {
        snprintf(err, errlen, "stdio: pipe: %s", strerror(errno));
        return NULL;
    }
    struct xport *x = xpi_new(&spawn_ops);
    pid_t pid = x ? fork() : -1;
    if (pid < 0) {
        snprintf(err, errlen, "stdio: cannot start %s: %s", argv[0], strerror(errno));
        close(in[0]); close(in[1]); close(out[0]); close(out[1]); close(ex[0]); close(ex[1]);
        free(x);
        return NULL;
    }
    if (pid == 0) {
        dup2(in[0], 0);
        dup2(out[1], 1);
        signal(SIGPIPE, SIG_DFL);
        execvp(argv[0], argv);
        int e = errno;
        if (write(ex[1], &e, sizeof e) < 0)
            _exit(127);
        _exit(127);
    }
    close(in[0]);
    close(out[1]);
    close(ex[1]);
    int e = 0;
    ssize_t k;
    while ((k = read(ex[0], &e, sizeof e)) < 0 && errno == EINTR)
        ;
    close(ex[0]);
    x->child = pid;
    x->fd = out[0];
    x->wfd = in[1];
    xpi_set_nonblock(x->fd);
    xpi_set_nonblock(x->wfd);
    snprintf(x->path, sizeof x->path, "%s", argv[0]);
    if (k == (ssize_t)sizeof e) {
        snprintf(err, errlen, "stdio: cannot start %s: %s", argv[0], strerror(e));
        spawn_close(x);
        return NULL;
    }
    return x;
}
