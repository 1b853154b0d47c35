/*
 * xport.c -- the operations of xport.h on any transport, through its table
 * (struct xport_ops, xport_impl.h).  It names no transport: the kinds'
 * differences are in their tables (a kind without accept is attached while
 * it is connected; a kind without connected is connected while it has a
 * data fd).  The constructors are the dispatchers' (xport_serve.c,
 * xport_attach.c).
 */
#include "xport_impl.h"

int xp_accept(struct xport *x, int timeout_ms)
{
    if (!x->ops->accept)
        return xp_connected(x) ? 1 : XP_ERR;
    return x->ops->accept(x, timeout_ms);
}

int xp_connected(const struct xport *x)
{
    return x->ops->connected ? x->ops->connected(x) : x->fd >= 0;
}

int xp_listening(const struct xport *x)
{
    return x->listening;
}

long xp_read(struct xport *x, void *buf, size_t n, int timeout_ms)
{
    return x->ops->read(x, buf, n, timeout_ms);
}

long xp_write(struct xport *x, const void *buf, size_t n, int timeout_ms)
{
    return x->ops->write(x, buf, n, timeout_ms);
}

void xp_drop(struct xport *x)
{
    if (x->ops->drop)
        x->ops->drop(x);
}

void xp_close(struct xport *x)
{
    if (x)
        x->ops->close(x);
}

int xp_fd(const struct xport *x)
{
    return x->fd;
}

const char *xp_kind(const struct xport *x)
{
    return x->ops->name;
}

const char *xp_path(const struct xport *x)
{
    return x->path;
}

const char *xp_serving(const struct xport *x)
{
    return x->serving[0] ? x->serving : NULL;
}

const char *xp_error(const struct xport *x)
{
    return x->err;
}
