/*
 * xport_unix.c -- unix:PATH, a unix-domain stream socket.  Serving: an
 * existing socket file at PATH is replaced (any other file is an error),
 * the file is removed again at xp_close.  Attaching: connect.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include "xport_impl.h"

static void unix_close(struct xport *x)
{
    xpi_sock_drop(x);
    if (x->lfd >= 0) {
        close(x->lfd);
        unlink(x->path);
    }
    free(x);
}

static const struct xport_ops unix_serve_ops = {
    .name = "unix", .read = xpi_fd_read, .write = xpi_fd_write, .accept = xpi_sock_accept,
    .drop = xpi_sock_drop, .close = unix_close,
};
static const struct xport_ops unix_attach_ops = {
    .name = "unix", .read = xpi_fd_read, .write = xpi_fd_write, .drop = xpi_sock_drop,
    .close = unix_close,
};

static int unix_addr(const char *path, struct sockaddr_un *sa, char *err, size_t errlen)
{
    memset(sa, 0, sizeof *sa);
    sa->sun_family = AF_UNIX;
    if (!path[0] || strlen(path) >= sizeof sa->sun_path) {
        snprintf(err, errlen, "unix:%s: %s", path, path[0] ? "path too long" : "expected unix:PATH");
        return -1;
    }
    memcpy(sa->sun_path, path, strlen(path));
    return 0;
}

struct xport *xpi_unix_serve(const char *path, char *err, size_t errlen)
{
    struct sockaddr_un sa;
    if (unix_addr(path, &sa, err, errlen) < 0)
        return NULL;
    struct stat st;
    if (lstat(path, &st) == 0) {
        if (!S_ISSOCK(st.st_mode)) {
            snprintf(err, errlen, "unix:%s: exists and is not a socket", path);
            return NULL;
        }
        unlink(path);
    }
    int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd < 0 || bind(fd, (struct sockaddr *)&sa, sizeof sa) < 0 || listen(fd, 4) < 0) {
        snprintf(err, errlen, "unix:%s: cannot listen: %s", path, strerror(errno));
        if (fd >= 0)
            close(fd);
        return NULL;
    }
    struct xport *x = xpi_new(&unix_serve_ops);
    if (!x) {
        close(fd);
        unlink(path);
        snprintf(err, errlen, "unix: out of memory");
        return NULL;
    }
    x->lfd = fd;
    x->listening = 1;
    snprintf(x->path, sizeof x->path, "%s", path);
    snprintf(x->serving, sizeof x->serving, "listening on unix:%s", x->path);
    return x;
}

struct xport *xpi_unix_attach(const char *path, int timeout_ms, char *err, size_t errlen)
{
    struct sockaddr_un sa;
    if (unix_addr(path, &sa, err, errlen) < 0)
        return NULL;
    int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (fd < 0 || xpi_connect(fd, &sa, sizeof sa, timeout_ms) < 0) {
        snprintf(err, errlen, "unix:%s: cannot connect: %s", path, strerror(errno));
        if (fd >= 0)
            close(fd);
        return NULL;
    }
    struct xport *x = xpi_new(&unix_attach_ops);
    if (!x) {
        close(fd);
        snprintf(err, errlen, "unix: out of memory");
        return NULL;
    }
    x->fd = x->wfd = fd;
    snprintf(x->path, sizeof x->path, "%s", path);
    return x;
}
