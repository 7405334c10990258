/* fuzz_lcm.c - libFuzzer target: dhl_check_state (src/lcmio.h), the check every joint-state
 * packet passes before anything decodes it.  input: one byte of options (need bits, which
 * robot name to expect), then the packet.  an independent reading of the joint_state_t
 * wire format here gives the verdict the check must reach, reason for reason in the
 * documented order (the largest state, fingerprint, sizes, n, needed vectors, finite numbers, robot); a packet
 * the check accepts must decode with LCM's own generated decoder to the same values.
 * (LCM's decoder is not fed anything else: it trusts declared lengths.)
 * build and run: make fuzz (tests/fuzz/run.sh). */
#include "dhsolve_joint_state_t.h"
#include "lcmio.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CHECK(c) do { if (!(c)) __builtin_trap(); } while (0)
#define NQ 6

static uint64_t be64(const uint8_t *p)
{
    uint64_t v = 0;
    for (int i = 0; i < 8; i++) v = v << 8 | p[i];
    return v;
}

static int32_t be32(const uint8_t *p)
{
    return (int32_t)((uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3]);
}

static double bed(const uint8_t *p)
{
    uint64_t u = be64(p);
    double d;
    memcpy(&d, &u, sizeof d);
    return d;
}

/* the verdict the check must give: -1 accept, else enum dhl_reject */
static int expected(const uint8_t *p, size_t len, const char *robot, int need)
{
    /* hash utime seq, a name of up to 64 bytes with its length, t, 4 lengths, 4 x NQ doubles */
    if (len > 8 + 8 + 8 + 4 + 64 + 8 + 16 + 4 * NQ * 8) return DHL_BAD_SIZE;
    if (len < 8) return DHL_BAD_SIZE;
    if ((int64_t)be64(p) != __dhsolve_joint_state_t_get_hash()) return DHL_BAD_TYPE;
    size_t off = 8 + 8 + 8;
    if (len < off + 4) return DHL_BAD_SIZE;
    int32_t slen = be32(p + off);
    off += 4;
    if (slen < 1 || (size_t)slen > len - off) return DHL_BAD_SIZE;
    const char *name = (const char *)p + off;
    if (memchr(name, 0, (size_t)slen) != name + slen - 1) return DHL_BAD_SIZE;
    off += (size_t)slen;
    if (len < off + 8 + 16) return DHL_BAD_SIZE;
    double t = bed(p + off);
    int32_t c[4];
    for (int i = 0; i < 4; i++) c[i] = be32(p + off + 8 + 4 * i);
    off += 24;
    uint64_t doubles = 0;
    for (int i = 0; i < 4; i++) {
        if (c[i] < 0) return DHL_BAD_SIZE;
        doubles += (uint64_t)c[i];
    }
    if (doubles * 8 != len - off) return DHL_BAD_SIZE;
    if (c[0] != NQ) return DHL_BAD_N;
    for (int i = 1; i < 4; i++) if (c[i] != 0 && c[i] != c[0]) return DHL_BAD_N;
    if ((need & DHL_NEED_QD) && !c[1]) return DHL_BAD_MISSING;
    if ((need & DHL_NEED_QDD) && !c[2]) return DHL_BAD_MISSING;
    if ((need & DHL_NEED_TAU) && !c[3]) return DHL_BAD_MISSING;
    if (!isfinite(t)) return DHL_BAD_VALUE;
    for (uint64_t k = 0; k < doubles; k++) if (!isfinite(bed(p + off + 8 * k))) return DHL_BAD_VALUE;
    if (robot && name[0] && strcmp(name, robot)) return DHL_BAD_ROBOT;
    return -1;
}

static long accepted, total;

static void report(void)
{
    fprintf(stderr, "fuzz_lcm: %ld of %ld packets accepted\n", accepted, total);
}

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc; (void)argv;
    atexit(report);
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1) return 0;
    int need = data[0] & 7;
    static const char *robots[4] = { NULL, "", "fuzz", "a-robot-name-longer-than-sixty-three-bytes-is-never-equal-to-a-short-one" };
    const char *robot = robots[(data[0] >> 3) & 3];
    const uint8_t *p = data + 1;
    size_t len = size - 1;
    dhl_state s;
    double buf[4 * NQ];
    char why[256] = "";
    int r = dhl_check_state(p, len, NQ, robot, need, &s, buf, why, sizeof why);
    total++;
    CHECK(r == expected(p, len, robot, need));
    if (r >= 0) {
        CHECK(r < DHL_NBAD && why[0] != 0 && dhl_reject_name(r) != NULL);
        return 0;
    }
    accepted++;
    /* accepted: LCM's decoder reads the same packet to the same numbers, consuming all of it */
    dhsolve_joint_state_t m;
    int used = dhsolve_joint_state_t_decode(p, 0, (int)len, &m);
    CHECK(used == (int)len);
    CHECK(m.utime == s.utime && m.seq == s.seq && m.n == s.n && s.n == NQ);
    CHECK(m.nqd == s.nqd && m.nqdd == s.nqdd && m.ntau == s.ntau);
    CHECK(memcmp(&m.t, &s.t, sizeof s.t) == 0);
    CHECK(strncmp(m.robot, s.robot, sizeof s.robot - 1) == 0);
    const double *mine[4] = { s.q, s.qd, s.qdd, s.tau }, *theirs[4] = { m.q, m.qd, m.qdd, m.tau };
    int cnt[4] = { s.n, s.nqd, s.nqdd, s.ntau };
    for (int i = 0; i < 4; i++) {
        CHECK((cnt[i] == 0) == (mine[i] == NULL));
        for (int k = 0; k < cnt[i]; k++) CHECK(isfinite(mine[i][k]) && memcmp(&mine[i][k], &theirs[i][k], 8) == 0);
    }
    dhsolve_joint_state_t_decode_cleanup(&m);
    return 0;
}
