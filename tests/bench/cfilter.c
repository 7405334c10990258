/* cfilter.c - the baseline of the stream benchmark: what a plain C program does with the
 * same stream.  built and run by tests/bench/stream.sh.
 *
 *   cfilter fk            UR5 forward kinematics of every line "q1 .. q6" on stdin (strtod),
 *                         16 numbers of T a line on stdout (printf %.17g): the textbook filter
 *   cfilter gen N G SEED  N lines of G uniform random numbers in [-pi, pi] (%.17g), fixed seed
 *   cfilter time OUT CMD [ARGS...]
 *                         runs CMD (stdin, stdout as given), writes "seconds peak_rss_kb status
 *                         cpu_seconds" to the file OUT: wall time (CLOCK_MONOTONIC), the
 *                         child's ru_maxrss and user + system time (getrusage), so no
 *                         /usr/bin/time is needed
 *
 * the UR5 table is robots/ur5.dh's (standard DH, d a alpha):
 *   0.089159 0 90 | 0 -0.425 0 | 0 -0.39225 0 | 0.10915 0 90 | 0.09465 0 -90 | 0.0823 0 0
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static const double D[6] = { 0.089159, 0, 0, 0.10915, 0.09465, 0.0823 };
static const double A[6] = { 0, -0.425, -0.39225, 0, 0, 0 };
static const double ALPHA[6] = { M_PI / 2, 0, 0, M_PI / 2, -M_PI / 2, 0 };

static void fk(const double q[6], double T[16])
{
    double M[16] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1 };
    for (int i = 0; i < 6; i++) {
        double ct = cos(q[i]), st = sin(q[i]), ca = cos(ALPHA[i]), sa = sin(ALPHA[i]);
        double L[16] = { ct, -st * ca, st * sa, A[i] * ct, st, ct * ca, -ct * sa, A[i] * st,
                         0, sa, ca, D[i], 0, 0, 0, 1 };
        double N[16];
        for (int r = 0; r < 4; r++)
            for (int c = 0; c < 4; c++)
                N[4 * r + c] = M[4 * r] * L[c] + M[4 * r + 1] * L[4 + c] + M[4 * r + 2] * L[8 + c] + M[4 * r + 3] * L[12 + c];
        memcpy(M, N, sizeof M);
    }
    memcpy(T, M, sizeof M);
}

static int run_fk(void)
{
    char line[4096];
    static char obuf[1 << 16];
    setvbuf(stdout, obuf, _IOFBF, sizeof obuf);
    while (fgets(line, sizeof line, stdin)) {
        double q[6], T[16];
        char *p = line, *e;
        int n = 0;
        while (n < 6) {
            q[n] = strtod(p, &e);
            if (e == p) break;
            p = e;
            n++;
        }
        if (n != 6) continue;
        fk(q, T);
        for (int i = 0; i < 16; i++) printf(i < 15 ? "%.17g " : "%.17g\n", T[i]);
    }
    return fflush(stdout) ? 2 : 0;
}

/* splitmix64: a fixed stream of numbers, the same on every machine */
static uint64_t sm_state;
static double uniform(void)
{
    uint64_t z = (sm_state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return (double)(z >> 11) / 9007199254740992.0;
}

static int run_gen(long n, int g, unsigned long seed)
{
    static char obuf[1 << 16];
    setvbuf(stdout, obuf, _IOFBF, sizeof obuf);
    sm_state = seed;
    for (long i = 0; i < n; i++)
        for (int k = 0; k < g; k++)
            if (printf(k + 1 < g ? "%.17g " : "%.17g\n", (2 * uniform() - 1) * M_PI) < 0) return 2;
    return fflush(stdout) ? 2 : 0;
}

static int run_time(const char *out, char **cmd)
{
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    pid_t pid = fork();
    if (pid < 0) { perror("cfilter: fork"); return 2; }
    if (pid == 0) {
        execvp(cmd[0], cmd);
        perror(cmd[0]);
        _exit(127);
    }
    int st;
    struct rusage ru;
    if (wait4(pid, &st, 0, &ru) < 0) { perror("cfilter: wait4"); return 2; }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    FILE *f = fopen(out, "w");
    if (!f) { perror(out); return 2; }
    double cpu = (double)(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) + 1e-6 * (double)(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
    fprintf(f, "%.6f %ld %d %.6f\n", (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec),
            ru.ru_maxrss, WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st), cpu);
    return fclose(f) ? 2 : 0;
}

int main(int argc, char **argv)
{
    if (argc >= 4 && !strcmp(argv[1], "time")) return run_time(argv[2], argv + 3);
    if (argc == 2 && !strcmp(argv[1], "fk")) return run_fk();
    if (argc == 5 && !strcmp(argv[1], "gen")) return run_gen(atol(argv[2]), atoi(argv[3]), strtoul(argv[4], NULL, 10));
    fprintf(stderr, "usage: cfilter fk | cfilter gen N G SEED | cfilter time OUT CMD [ARGS...]\n");
    return 2;
}
