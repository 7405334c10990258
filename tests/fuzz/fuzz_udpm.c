/* fuzz_udpm.c - libFuzzer target: serve's udpm receiver (src/udpm_recv.h), the datagram
 * checks and the bounded reassembly that stand between the network and dhl_check_state.
 * input: one byte of options, then datagrams, each as a 2-byte big-endian length, a
 * sender byte and the bytes.  option bit 7 set: the rest is a udpm URL for dhl_udpm_parse
 * instead.  invariants: a message comes out only on a wanted channel, whole (no longer
 * than the store's max, an LC02 payload equal to its datagram's tail), and then goes
 * through dhl_check_state from a heap block of exactly its size (so ASan sees any read
 * past it); a parsed URL has its fields in range.
 * build and run: make fuzz (tests/fuzz/run.sh). */
#include "lcmio.h"
#include "udpm_recv.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CHECK(c) do { if (!(c)) __builtin_trap(); } while (0)
#define NQ 6

static long messages, datagrams;

static void report(void)
{
    fprintf(stderr, "fuzz_udpm: %ld messages out of %ld datagrams\n", messages, datagrams);
}

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc; (void)argv;
    atexit(report);
    return 0;
}

/* DHSOLVE_STATE and LCM_SELF_TEST, as serve takes them */
static int want(void *user, const char *channel)
{
    (void)user;
    CHECK(strlen(channel) <= DHL_CHANNEL_MAX);
    return !strcmp(channel, "DHSOLVE_STATE") || !strcmp(channel, "LCM_SELF_TEST");
}

static void url(const uint8_t *data, size_t size)
{
    char u[256];
    size_t n = size < sizeof u - 1 ? size : sizeof u - 1;
    memcpy(u, data, n);
    u[n] = 0;
    dhl_udpm_params p;
    char err[200] = "";
    if (dhl_udpm_parse(u, &p, err, sizeof err)) { CHECK(err[0] != 0); return; }
    CHECK(p.ttl >= 0 && p.ttl <= 255 && p.port >= 1 && p.port <= 65535);
    CHECK(p.recv_buf_size >= 0 && p.recv_buf_size <= DHL_RECV_BUF_MAX);
    CHECK((p.group >> 28) == 0xE && (p.transmit_only == 0 || p.transmit_only == 1));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1) return 0;
    if (data[0] & 0x80) { url(data + 1, size - 1); return 0; }
    /* serve's bound for a six-joint robot, or a larger store */
    size_t max = (data[0] & 1) ? dhl_state_max_size(NQ) : 4096;
    dhl_rx *r = dhl_rx_new(max, want, NULL);
    CHECK(r != NULL);
    size_t at = 1;
    while (size - at >= 3) {
        size_t len = (size_t)data[at] << 8 | data[at + 1];
        uint64_t sender = data[at + 2] & 7;
        at += 3;
        if (len > size - at) len = size - at;
        uint8_t *pkt = malloc(len ? len : 1);
        CHECK(pkt != NULL);
        memcpy(pkt, data + at, len);
        at += len;
        datagrams++;
        const char *channel;
        const void *msg;
        size_t msize;
        if (dhl_rx_datagram(r, pkt, len, sender, &channel, &msg, &msize)) {
            messages++;
            CHECK(msize <= max && want(NULL, channel));
            if (len >= 4 && pkt[3] == 0x32) {
                /* LC02: the payload is the datagram after the channel's NUL */
                CHECK(msize <= len && (const uint8_t *)msg == pkt + len - msize);
                CHECK(len - msize == 8 + strlen(channel) + 1);
            }
            uint8_t *copy = malloc(msize ? msize : 1);
            CHECK(copy != NULL);
            memcpy(copy, msg, msize);
            dhl_state s;
            double buf[4 * NQ];
            char why[400];
            int v = dhl_check_state(copy, msize, NQ, "fuzz", 0, &s, buf, why, sizeof why);
            CHECK(v == -1 || (v >= 0 && v < DHL_NBAD));
            free(copy);
        }
        free(pkt);
    }
    CHECK(dhl_rx_dropped(r, -1) >= 0 && dhl_rx_ignored(r) >= 0);
    dhl_rx_free(r);
    return 0;
}
