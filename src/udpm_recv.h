/* udpm_recv.h - serve's own receiver for LCM's udpm provider.  liblcm 1.3.1's receive
 * path trusts the datagrams (its fragment check wraps a uint32 and memcpy's past its
 * buffer; a channel without a NUL becomes a 4 GB message), so serve never hands it a
 * datagram: it opens the multicast socket itself and parses LCM's wire format here.
 * publishing stays on liblcm.
 *
 * wire format (LCM's UDP multicast protocol, all big-endian):
 *   LC02  magic 0x4c433032, seqno; channel NUL-terminated; payload          (one datagram)
 *   LC03  magic 0x4c433033, seqno, msg_size, fragment_offset (u32), fragment_no,
 *         n_fragments (u16); fragment 0: channel NUL-terminated, then data; others: data
 * a channel has at most 63 bytes.  every field is checked by subtraction (never by a sum
 * that can wrap); a message longer than the store's max_size is dropped at its first
 * datagram; fragments must arrive in order (as LCM sends them) and fill the message
 * exactly; channels nobody wants are dropped before anything is copied. */
#ifndef DH_UDPM_RECV_H
#define DH_UDPM_RECV_H

#include <stddef.h>
#include <stdint.h>

#define DHL_CHANNEL_MAX 63          /* LCM's longest channel name, bytes */
#define DHL_UDPM_SLOTS 4            /* messages in reassembly at once */

/* why a datagram never became a message */
enum dhl_drop {
    DHL_DROP_KERNEL,        /* the socket buffer was full (SO_RXQ_OVFL) */
    DHL_DROP_MALFORMED,     /* bad magic, cut header, channel without NUL or too long, bad fields */
    DHL_DROP_FRAGMENT,      /* a fragment that does not continue its message */
    DHL_DROP_OVERSIZE,      /* longer than the largest message serve accepts */
    DHL_DROP_INCOMPLETE,    /* a message still missing fragments when its slot was taken */
    DHL_NDROP
};
const char *dhl_drop_name(int why);

/* ---- reassembly (pure, no I/O; the fuzz target drives it) ---- */

typedef struct dhl_rx dhl_rx;
/* nonzero when messages on channel are wanted */
typedef int (*dhl_rx_want_fn)(void *user, const char *channel);

/* a store of DHL_UDPM_SLOTS messages of at most max_size bytes each, allocated once
 * (max_size >= 1).  allocates. */
dhl_rx *dhl_rx_new(size_t max_size, dhl_rx_want_fn want, void *user);
void dhl_rx_free(dhl_rx *r);
/* one datagram of len bytes from sender (address and port as one key).  returns 1 when it
 * completes a wanted message: *channel, *data, *size hold it until the next call (data may
 * point into pkt); else 0: stored, ignored (another channel, or a fragment of a message
 * not in the store) or dropped (counted by enum dhl_drop). */
int dhl_rx_datagram(dhl_rx *r, const void *pkt, size_t len, uint64_t sender,
                    const char **channel, const void **data, size_t *size);
long dhl_rx_dropped(const dhl_rx *r, int why);     /* why < 0: all */
long dhl_rx_ignored(const dhl_rx *r);

/* ---- udpm URLs ---- */

typedef struct {
    uint32_t group;         /* IPv4 multicast address, host order */
    int port;               /* 1..65535 */
    int ttl;                /* 0..255 */
    long recv_buf_size;     /* 0: the kernel's default */
    int transmit_only;
} dhl_udpm_params;

/* "udpm://[GROUP[:PORT]][?ttl=N&recv_buf_size=N&transmit_only=0|1]" with LCM's defaults
 * (239.255.76.67:7667, ttl 0); 0, or -1 with err saying what is wrong.  pure. */
int dhl_udpm_parse(const char *url, dhl_udpm_params *p, char *err, size_t errsize);
#define DHL_RECV_BUF_MAX (1L << 30)

/* ---- the socket ---- */

typedef struct dhl_udpm dhl_udpm;
/* bind the group's port (SO_REUSEADDR and SO_REUSEPORT, as liblcm, so lcm-logger and
 * others share it), join the group on the interface its route names, ask for
 * recv_buf_size; messages go through a dhl_rx of max_size.  NULL with err.  allocates. */
dhl_udpm *dhl_udpm_open(const dhl_udpm_params *p, size_t max_size, dhl_rx_want_fn want,
                        void *user, char *err, size_t errsize);
void dhl_udpm_close(dhl_udpm *u);
/* wait up to timeout_ms for datagrams and take them until one completes a message:
 * 1 with the message (valid until the next call), 0 when none completed (timeout, a
 * signal), -1 on a socket error with err */
int dhl_udpm_recv(dhl_udpm *u, int timeout_ms, const char **channel, const void **data,
                  size_t *size, char *err, size_t errsize);
long dhl_udpm_dropped(const dhl_udpm *u, int why);  /* why < 0: all */
/* read the kernel's drop count now (it comes with datagrams: a blocked reader sees it late) */
void dhl_udpm_sync(dhl_udpm *u);
long dhl_udpm_ignored(const dhl_udpm *u);

#endif
