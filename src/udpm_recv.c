/* udpm_recv.c - LCM's udpm wire format received without liblcm: datagram checks,
 * bounded reassembly, the multicast socket.  see udpm_recv.h. */
#include "udpm_recv.h"

#include <arpa/inet.h>
#include <linux/sock_diag.h>
#include <errno.h>
#include <netinet/in.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#define MAGIC_SHORT 0x4c433032u
#define MAGIC_LONG  0x4c433033u
#define SHORT_HDR 8
#define LONG_HDR 20

const char *dhl_drop_name(int why)
{
    static const char *names[DHL_NDROP] = { "kernel", "malformed", "fragment", "oversize", "incomplete" };
    return why >= 0 && why < DHL_NDROP ? names[why] : "?";
}

/* ---- reassembly ---- */

typedef struct {
    int used;
    uint64_t sender;
    uint32_t seqno, size, off;  /* off: bytes in so far = the next fragment's offset */
    uint16_t nfrag, next;       /* next: the fragment number expected */
    unsigned long tick;         /* when the slot was taken, for eviction */
    char channel[DHL_CHANNEL_MAX + 1];
    unsigned char *buf;         /* size bytes (<= max_size) */
} slot;

struct dhl_rx {
    size_t max_size;
    dhl_rx_want_fn want;
    void *user;
    slot s[DHL_UDPM_SLOTS];
    unsigned long tick;
    long dropped[DHL_NDROP], ignored;
};

dhl_rx *dhl_rx_new(size_t max_size, dhl_rx_want_fn want, void *user)
{
    if (max_size < 1) return NULL;
    dhl_rx *r = calloc(1, sizeof *r);
    if (!r) return NULL;
    r->max_size = max_size;
    r->want = want;
    r->user = user;
    for (int i = 0; i < DHL_UDPM_SLOTS; i++)
        if (!(r->s[i].buf = malloc(max_size))) { dhl_rx_free(r); return NULL; }
    return r;
}

void dhl_rx_free(dhl_rx *r)
{
    if (!r) return;
    for (int i = 0; i < DHL_UDPM_SLOTS; i++) free(r->s[i].buf);
    free(r);
}

long dhl_rx_dropped(const dhl_rx *r, int why)
{
    if (why >= 0) return why < DHL_NDROP ? r->dropped[why] : 0;
    long n = 0;
    for (int i = 0; i < DHL_NDROP; i++) n += r->dropped[i];
    return n;
}

long dhl_rx_ignored(const dhl_rx *r) { return r->ignored; }

static uint32_t be32(const unsigned char *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

static uint16_t be16(const unsigned char *p) { return (uint16_t)(p[0] << 8 | p[1]); }

static int drop(dhl_rx *r, int why)
{
    r->dropped[why]++;
    return 0;
}

/* the channel at p (at most avail bytes): its length, or -1 when no NUL ends it within
 * DHL_CHANNEL_MAX + 1 bytes */
static int channel_len(const unsigned char *p, size_t avail)
{
    size_t n = avail < DHL_CHANNEL_MAX + 1 ? avail : DHL_CHANNEL_MAX + 1;
    const unsigned char *z = memchr(p, 0, n);
    return z ? (int)(z - p) : -1;
}

static int wanted(dhl_rx *r, const char *channel)
{
    if (r->want && !r->want(r->user, channel)) { r->ignored++; return 0; }
    return 1;
}

/* a slot for a new message from sender: its own earlier one, a free one, or the oldest
 * (a message still in progress there is dropped) */
static slot *take_slot(dhl_rx *r, uint64_t sender)
{
    slot *best = NULL;
    for (int i = 0; i < DHL_UDPM_SLOTS; i++) {
        slot *s = &r->s[i];
        if (s->used && s->sender == sender) { best = s; break; }
        if (!best || (best->used && (!s->used || s->tick < best->tick))) best = s;
    }
    if (best->used) r->dropped[DHL_DROP_INCOMPLETE]++;
    best->used = 1;
    best->tick = ++r->tick;
    return best;
}

static int short_message(dhl_rx *r, const unsigned char *p, size_t len, const char **channel,
                         const void **data, size_t *size)
{
    int cl = channel_len(p + SHORT_HDR, len - SHORT_HDR);
    if (cl < 0) return drop(r, DHL_DROP_MALFORMED);
    const char *ch = (const char *)p + SHORT_HDR;
    if (!wanted(r, ch)) return 0;
    size_t n = len - SHORT_HDR - (size_t)cl - 1;
    if (n > r->max_size) return drop(r, DHL_DROP_OVERSIZE);
    *channel = ch;
    *data = p + SHORT_HDR + cl + 1;
    *size = n;
    return 1;
}

static int fragment(dhl_rx *r, const unsigned char *p, size_t len, uint64_t sender,
                    const char **channel, const void **data, size_t *size)
{
    if (len < LONG_HDR) return drop(r, DHL_DROP_MALFORMED);
    uint32_t seqno = be32(p + 4), msize = be32(p + 8), off = be32(p + 12);
    uint16_t no = be16(p + 16), nfrag = be16(p + 18);
    if (nfrag == 0 || no >= nfrag || msize == 0 || off > msize)
        return drop(r, DHL_DROP_MALFORMED);
    const unsigned char *d = p + LONG_HDR;
    size_t n = len - LONG_HDR;
    slot *s = NULL;
    if (no == 0) {
        if (off != 0) return drop(r, DHL_DROP_MALFORMED);
        int cl = channel_len(d, n);
        if (cl < 0) return drop(r, DHL_DROP_MALFORMED);
        if (!wanted(r, (const char *)d)) return 0;
        if (msize > r->max_size) return drop(r, DHL_DROP_OVERSIZE);
        n -= (size_t)cl + 1;
        if (n > msize) return drop(r, DHL_DROP_MALFORMED);
        s = take_slot(r, sender);
        memcpy(s->channel, d, (size_t)cl + 1);
        d += cl + 1;
        s->sender = sender;
        s->seqno = seqno;
        s->size = msize;
        s->nfrag = nfrag;
        s->next = 0;
        s->off = 0;
    } else {
        for (int i = 0; i < DHL_UDPM_SLOTS && !s; i++)
            if (r->s[i].used && r->s[i].sender == sender && r->s[i].seqno == seqno) s = &r->s[i];
        /* another channel's message, or one whose start was dropped */
        if (!s) { r->ignored++; return 0; }
        if (s->size != msize || s->nfrag != nfrag || s->next != no || s->off != off ||
            n > s->size - s->off) {
            s->used = 0;
            return drop(r, DHL_DROP_FRAGMENT);
        }
    }
    /* off == s->off <= s->size and n <= s->size - s->off: the copy stays inside buf */
    memcpy(s->buf + s->off, d, n);
    s->off += (uint32_t)n;
    s->next++;
    if (s->next < s->nfrag) {
        if (s->off < s->size) return 0;
        s->used = 0;    /* full before its last fragment */
        return drop(r, DHL_DROP_FRAGMENT);
    }
    s->used = 0;
    if (s->off != s->size) return drop(r, DHL_DROP_FRAGMENT);
    *channel = s->channel;
    *data = s->buf;
    *size = s->size;
    return 1;
}

int dhl_rx_datagram(dhl_rx *r, const void *pkt, size_t len, uint64_t sender,
                    const char **channel, const void **data, size_t *size)
{
    const unsigned char *p = pkt;
    if (len < SHORT_HDR) return drop(r, DHL_DROP_MALFORMED);
    uint32_t magic = be32(p);
    if (magic == MAGIC_SHORT) return short_message(r, p, len, channel, data, size);
    if (magic == MAGIC_LONG) return fragment(r, p, len, sender, channel, data, size);
    return drop(r, DHL_DROP_MALFORMED);
}

/* ---- URLs ---- */

/* a decimal integer in [lo, hi], all of s */
static int parse_int(const char *s, size_t n, long lo, long hi, long *out)
{
    long v = 0;
    if (n == 0 || n > 12) return -1;
    for (size_t i = 0; i < n; i++) {
        if (s[i] < '0' || s[i] > '9') return -1;
        v = v * 10 + (s[i] - '0');
    }
    if (v < lo || v > hi) return -1;
    *out = v;
    return 0;
}

int dhl_udpm_parse(const char *url, dhl_udpm_params *p, char *err, size_t es)
{
    memset(p, 0, sizeof *p);
    p->group = 0xEFFF4C43u;     /* 239.255.76.67 */
    p->port = 7667;
    if (strncmp(url, "udpm://", 7)) { snprintf(err, es, "not a udpm:// URL"); return -1; }
    const char *net = url + 7, *q = strchr(net, '?');
    size_t nlen = q ? (size_t)(q - net) : strlen(net);
    if (nlen) {
        const char *colon = memchr(net, ':', nlen);
        size_t alen = colon ? (size_t)(colon - net) : nlen;
        char a[64];
        struct in_addr in;
        if (alen >= sizeof a) { snprintf(err, es, "the group address is too long"); return -1; }
        memcpy(a, net, alen);
        a[alen] = 0;
        if (inet_pton(AF_INET, a, &in) != 1) {
            snprintf(err, es, "'%s' is not an IPv4 address", a);
            return -1;
        }
        p->group = ntohl(in.s_addr);
        if ((p->group >> 28) != 0xE) {
            snprintf(err, es, "%s is not a multicast group (224.0.0.0 to 239.255.255.255)", a);
            return -1;
        }
        long v;
        if (colon) {
            if (parse_int(colon + 1, nlen - alen - 1, 1, 65535, &v)) {
                snprintf(err, es, "the port '%.*s' is not a number from 1 to 65535",
                         (int)(nlen - alen - 1 > 20 ? 20 : nlen - alen - 1), colon + 1);
                return -1;
            }
            p->port = (int)v;
        }
    }
    for (const char *o = q ? q + 1 : NULL; o && *o; ) {
        const char *end = strchr(o, '&');
        size_t olen = end ? (size_t)(end - o) : strlen(o);
        const char *eq = memchr(o, '=', olen);
        size_t klen = eq ? (size_t)(eq - o) : olen;
        const char *val = eq ? eq + 1 : o + olen;
        size_t vlen = eq ? olen - klen - 1 : 0;
        long v;
#define KEY(k) (klen == sizeof k - 1 && !memcmp(o, k, klen))
        if (KEY("ttl")) {
            if (parse_int(val, vlen, 0, 255, &v)) {
                snprintf(err, es, "ttl '%.*s' is not a number from 0 to 255", (int)(vlen > 20 ? 20 : vlen), val);
                return -1;
            }
            p->ttl = (int)v;
        } else if (KEY("recv_buf_size")) {
            if (parse_int(val, vlen, 1, DHL_RECV_BUF_MAX, &v)) {
                snprintf(err, es, "recv_buf_size '%.*s' is not a number of bytes from 1 to %ld",
                         (int)(vlen > 20 ? 20 : vlen), val, DHL_RECV_BUF_MAX);
                return -1;
            }
            p->recv_buf_size = v;
        } else if (KEY("transmit_only")) {
            if (parse_int(val, vlen, 0, 1, &v)) {
                snprintf(err, es, "transmit_only '%.*s' is not 0 or 1", (int)(vlen > 20 ? 20 : vlen), val);
                return -1;
            }
            p->transmit_only = (int)v;
        } else {
            snprintf(err, es, "unknown udpm option '%.*s' (udpm takes ttl, recv_buf_size, transmit_only)",
                     (int)(klen > 40 ? 40 : klen), o);
            return -1;
        }
#undef KEY
        o = end ? end + 1 : NULL;
    }
    return 0;
}

/* ---- the socket ---- */

struct dhl_udpm {
    int fd;
    dhl_rx *rx;
    uint32_t kernel_drops;      /* the socket's SO_RXQ_OVFL count */
    unsigned char pkt[65536];   /* the largest UDP payload over IPv4 is 65507 */
};

dhl_udpm *dhl_udpm_open(const dhl_udpm_params *p, size_t max_size, dhl_rx_want_fn want,
                        void *user, char *err, size_t es)
{
    dhl_udpm *u = calloc(1, sizeof *u);
    if (!u || !(u->rx = dhl_rx_new(max_size, want, user))) {
        free(u);
        snprintf(err, es, "out of memory");
        return NULL;
    }
    const char *what = "socket";
    int one = 1, zero = 0;
    u->fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (u->fd < 0) goto fail;
    what = "SO_REUSEADDR";
    if (setsockopt(u->fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one)) goto fail;
#ifdef SO_REUSEPORT
    what = "SO_REUSEPORT";
    if (setsockopt(u->fd, SOL_SOCKET, SO_REUSEPORT, &one, sizeof one)) goto fail;
#endif
    if (p->recv_buf_size > 0) {
        int rb = (int)p->recv_buf_size;
        what = "SO_RCVBUF";
        if (setsockopt(u->fd, SOL_SOCKET, SO_RCVBUF, &rb, sizeof rb)) goto fail;
    }
    /* count the datagrams the kernel drops when the buffer is full */
    what = "SO_RXQ_OVFL";
    if (setsockopt(u->fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one)) goto fail;
    /* only this group: bound to its address, and not every group some other socket joined */
    struct sockaddr_in a;
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(p->group);
    a.sin_port = htons((uint16_t)p->port);
    what = "bind";
    if (bind(u->fd, (struct sockaddr *)&a, sizeof a)) goto fail;
#ifdef IP_MULTICAST_ALL
    what = "IP_MULTICAST_ALL";
    if (setsockopt(u->fd, IPPROTO_IP, IP_MULTICAST_ALL, &zero, sizeof zero)) goto fail;
#endif
    (void)zero;
    /* INADDR_ANY: the kernel joins on the interface the group's route names, as liblcm */
    struct ip_mreq mr;
    mr.imr_multiaddr.s_addr = htonl(p->group);
    mr.imr_interface.s_addr = htonl(INADDR_ANY);
    what = "IP_ADD_MEMBERSHIP";
    if (setsockopt(u->fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mr, sizeof mr)) goto fail;
    return u;
fail:
    snprintf(err, es, "udpm receive socket: %s: %s", what, strerror(errno));
    dhl_udpm_close(u);
    return NULL;
}

void dhl_udpm_close(dhl_udpm *u)
{
    if (!u) return;
    if (u->fd >= 0) close(u->fd);
    dhl_rx_free(u->rx);
    free(u);
}

/* the kernel's drop count now: a datagram carries the count of when it was queued, so a
 * reader that was blocked sees the drops late; SO_MEMINFO has them (Linux 4.12) */
void dhl_udpm_sync(dhl_udpm *u)
{
#if defined(SO_MEMINFO)
    uint32_t mi[SK_MEMINFO_VARS];
    socklen_t len = sizeof mi;
    if (getsockopt(u->fd, SOL_SOCKET, SO_MEMINFO, mi, &len) == 0 && len > SK_MEMINFO_DROPS * sizeof mi[0] &&
        mi[SK_MEMINFO_DROPS] > u->kernel_drops)
        u->kernel_drops = mi[SK_MEMINFO_DROPS];
#else
    (void)u;
#endif
}
long dhl_udpm_dropped(const dhl_udpm *u, int why)
{
    long k = u->kernel_drops;
    if (why == DHL_DROP_KERNEL) return k;
    return dhl_rx_dropped(u->rx, why) + (why < 0 ? k : 0);
}

long dhl_udpm_ignored(const dhl_udpm *u) { return dhl_rx_ignored(u->rx); }

int dhl_udpm_recv(dhl_udpm *u, int timeout_ms, const char **channel, const void **data,
                  size_t *size, char *err, size_t es)
{
    int waited = 0;
    /* a bounded batch, so a flood still lets the caller look at its stop flags */
    for (int k = 0; k < 1024; k++) {
        struct sockaddr_in from;
        union { char b[CMSG_SPACE(sizeof(uint32_t))]; struct cmsghdr align; } cb;
        struct iovec iov = { u->pkt, sizeof u->pkt };
        struct msghdr mh;
        memset(&mh, 0, sizeof mh);
        mh.msg_name = &from;
        mh.msg_namelen = sizeof from;
        mh.msg_iov = &iov;
        mh.msg_iovlen = 1;
        mh.msg_control = cb.b;
        mh.msg_controllen = sizeof cb.b;
        ssize_t n = recvmsg(u->fd, &mh, MSG_DONTWAIT);
        if (n < 0) {
            if (errno == EINTR) return 0;
            if (errno != EAGAIN && errno != EWOULDBLOCK) {
                snprintf(err, es, "udpm receive: %s", strerror(errno));
                return -1;
            }
            if (waited) return 0;
            struct pollfd pf = { u->fd, POLLIN, 0 };
            int r = poll(&pf, 1, timeout_ms < 0 ? 0 : timeout_ms);
            if (r == 0 || (r < 0 && errno == EINTR)) return 0;
            if (r < 0) { snprintf(err, es, "udpm poll: %s", strerror(errno)); return -1; }
            waited = 1;
            continue;
        }
        for (struct cmsghdr *c = CMSG_FIRSTHDR(&mh); c; c = CMSG_NXTHDR(&mh, c))
            if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
                uint32_t d;
                memcpy(&d, CMSG_DATA(c), sizeof d);
                if (d > u->kernel_drops) u->kernel_drops = d;
            }
        if (mh.msg_flags & MSG_TRUNC) { u->rx->dropped[DHL_DROP_MALFORMED]++; continue; }
        uint64_t sender = (uint64_t)ntohl(from.sin_addr.s_addr) << 16 | ntohs(from.sin_port);
        if (dhl_rx_datagram(u->rx, u->pkt, (size_t)n, sender, channel, data, size)) return 1;
    }
    return 0;
}
