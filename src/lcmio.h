/* lcmio.h - dhsolve's LCM edge: output records as LCM messages, and joint-state requests
 * for serve.  the only module that calls LCM.  errors are values: a call that fails
 * returns nonzero and dhl_error() says why; nothing here prints (LCM 1.3.1 itself writes
 * a few lines to stderr when it cannot start, and that cannot be switched off).
 *
 * messages (src/dhsolve_*.lcm, package dhsolve): every one carries utime, seq and robot.
 *   pose_t         fk: T, frames (--all)
 *   jacobian_t     jac: J; rank: rank, full, singular, manipulability, condition, sigma,
 *                  lost, nullspace, task
 *   dynamics_t     dyn: D, C, g, christoffel; id: tau; fd: qdd
 *   joint_state_t  records made of joint values (q, qd, qdd, tau, t), and serve's requests
 *   record_t       any other verb's record, item for item (src/out.h)
 * the doubles are copied from the verb's items, so a message carries the very numbers
 * that the plain, csv and json outputs print. */
#ifndef DH_LCMIO_H
#define DH_LCMIO_H

#include <stddef.h>
#include <stdint.h>

#include "out.h"
#include "udpm_recv.h"

typedef struct dhl dhl;

enum dhl_type { DHL_POSE, DHL_JACOBIAN, DHL_DYNAMICS, DHL_JOINT_STATE, DHL_RECORD };

/* open LCM at url (NULL: $LCM_DEFAULT_URL, else LCM's default udpm).  the URL's options
 * are checked first (udpm: ttl 0-255, port 1-65535, recv_buf_size 1 B-1 GiB,
 * transmit_only; file: mode, speed, start_timestamp; memq: none; an unknown one is an
 * error).  returns NULL with err filled when the URL is bad or LCM cannot start (no
 * multicast route).  allocates. */
dhl *dhl_open(const char *url, char *err, size_t errsize);
/* unsubscribe and close; a file:// log is complete only after this */
void dhl_close(dhl *l);
const char *dhl_error(const dhl *l);
/* the lcm_t underneath (lcm_t *), for tests and tools that subscribe beside dhl */
void *dhl_lcm(dhl *l);

/* ---- publishing ---- */

/* where and as whom dhl_publish publishes: channel (1 to 63 bytes, as LCM takes it; -1
 * otherwise), the robot's name and n, the verb's name (record_t), and rate (messages/s,
 * 0 = unpaced).  copies the strings. */
int dhl_publisher(dhl *l, const char *channel, const char *robot, int nq, const char *verb, double rate);
/* from now on records carry this utime and seq (serve: the request's); without it a
 * record carries the current time and seq 0, 1, 2, ... */
void dhl_stamp(dhl *l, int64_t utime, int64_t seq);
/* the message type that items map to, guessed from their keys (for tests and tools:
 * dhsolve itself publishes a verb's records as the type its verb row names) */
int dhl_type_of(const dhl *l, const dh_item *items, int n);
const char *dhl_type_name(int type);
/* encode one record into the internal buffer: returns its length and sets *data, or -1 */
int dhl_encode(dhl *l, const dh_item *items, int n, const void **data);
/* the same as the message type (enum dhl_type) the caller names */
int dhl_encode_as(dhl *l, int type, const dh_item *items, int n, const void **data);
/* encode and publish one record, paced by rate; 0, or -1 with dhl_error set */
int dhl_publish(dhl *l, const dh_item *items, int n);
int dhl_publish_as(dhl *l, int type, const dh_item *items, int n);
long dhl_published(const dhl *l);

/* ---- receiving joint states (serve) ---- */

/* what a request must hold, as bits */
enum { DHL_NEED_QD = 1, DHL_NEED_QDD = 2, DHL_NEED_TAU = 4 };

/* why a packet was rejected */
enum dhl_reject {
    DHL_BAD_TYPE,       /* not a dhsolve.joint_state_t (fingerprint) */
    DHL_BAD_SIZE,       /* a declared size does not match the packet's length */
    DHL_BAD_N,          /* n is not the robot's, or qd/qdd/tau neither 0 nor n long */
    DHL_BAD_MISSING,    /* a vector the verb needs is absent */
    DHL_BAD_VALUE,      /* NaN or infinity */
    DHL_BAD_ROBOT,      /* names another robot */
    DHL_NBAD
};
const char *dhl_reject_name(int why);

/* a checked request; the vectors point into the caller's buffer */
typedef struct {
    int64_t utime, seq;
    char robot[64];
    double t;
    int n, nqd, nqdd, ntau;
    const double *q, *qd, *qdd, *tau;
} dhl_state;

/* the largest joint_state_t a robot of nq coordinates accepts: 116 + 32 nq bytes (a robot
 * name of up to 64 bytes) */
size_t dhl_state_max_size(int nq);

/* check one packet before anything decodes it: its length against dhl_state_max_size
 * (before reading a byte), the fingerprint, every declared size
 * against the bytes that are there (exactly, no trailing bytes), n == nq, qd/qdd/tau of
 * length 0 or n, the vectors in need, finite numbers, and the robot name ("" is any).
 * buf holds 4 * nq doubles and receives the vectors.  returns -1 when the packet is
 * good (s filled), else its enum dhl_reject with why filled.  pure. */
int dhl_check_state(const void *data, size_t len, int nq, const char *robot, int need,
                    dhl_state *s, double *buf, char *why, size_t whysize);

/* encode a joint state (for requesters and tests); returns the length or -1 */
int dhl_encode_state(dhl *l, const dhl_state *s, const void **data);

typedef void (*dhl_state_fn)(void *user, const dhl_state *s);
typedef void (*dhl_reject_fn)(void *user, int why, const char *msg);

/* subscribe to joint states on channel (a regex, anchored at both ends); every packet
 * goes through dhl_check_state, then to on_state or on_reject.  packets on the publisher's
 * own channel are ignored.  udpm:// is received by udpm_recv.c, never by liblcm (its
 * reassembly of untrusted datagrams overflows), with a POSIX extended regex, a
 * reassembly store bounded by dhl_state_max_size and no queue but the socket's buffer;
 * memq:// and file:// go through liblcm (GLib regex; in-process or read on demand);
 * other providers are refused.  -1 when the receive side cannot start (a bad pattern,
 * the udpm self-test failed). */
int dhl_subscribe(dhl *l, const char *channel, int nq, const char *robot, int need,
                  dhl_state_fn on_state, dhl_reject_fn on_reject, void *user);
/* wait up to timeout_ms for one message and handle it: > 0 handled, 0 timed out,
 * -1 an error or the end of a file:// log */
int dhl_handle(dhl *l, int timeout_ms);
long dhl_rejected(const dhl *l, int why);   /* why < 0: all */
/* udpm datagrams that never became a message, by enum dhl_drop (why < 0: all) */
long dhl_dropped(const dhl *l, int why);
void dhl_sync_dropped(dhl *l);      /* the kernel's count up to now (before a count line) */

/* microseconds since the epoch */
int64_t dhl_now_us(void);

/* channels: results on DHSOLVE_<VERB> (DHSOLVE_FK, ...), joint states on DHSOLVE_STATE */
#define DHL_STATE_CHANNEL "DHSOLVE_STATE"
void dhl_default_channel(const char *verb, char *out, size_t size);

#endif
