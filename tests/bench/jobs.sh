#!/bin/sh
# jobs.sh - --jobs N: wall time and CPU time (user + system, all threads) of the heavy
# verbs with --jobs 1 and --jobs 2 .. the cores, the output checked byte-identical to
# --jobs 1, the load average before and after (other work on the cores takes the gain).
# best of 3 by wall time.
#
#   DHSOLVE=./dhsolve BUILD=build [BENCH_QUICK=1] sh tests/bench/jobs.sh     (make bench)
set -eu
DHSOLVE=${DHSOLVE:-./dhsolve}
BUILD=${BUILD:-build}
ROBOT=robots/ur5.dh
CORES=$(nproc)
if [ "${BENCH_QUICK:-0}" = 1 ]; then N=20000; else N=100000; fi
CF=$BUILD/bench/cfilter
mkdir -p "$BUILD/bench"
[ -x "$CF" ] || ${CC:-cc} -std=c11 -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -O2 -o "$CF" tests/bench/cfilter.c -lm
tmp=$(mktemp -d "${TMPDIR:-/tmp}/dhjobs.XXXXXX")
trap 'rm -rf "$tmp"' EXIT INT TERM
"$CF" gen "$N" 6 4 > "$tmp/q.rank"
"$CF" gen $((N / 4)) 12 5 > "$tmp/q.dyn"
"$DHSOLVE" fk "$ROBOT" < "$tmp/q.rank" | head -n $((N / 20)) > "$tmp/q.ik"
: > "$tmp/q.scan"

# input cmd...: best of 3 wall and its CPU; the output of the run into $tmp/out
best() {
    in=$1
    shift
    bw="" bc=""
    for k in 1 2 3; do
        "$CF" time "$tmp/t" "$@" < "$in" > "$tmp/out"
        read -r s rss st c < "$tmp/t"
        [ "$st" = 0 ] || { echo "jobs.sh: $* exited with status $st" >&2; exit 1; }
        if [ -z "$bw" ] || awk -v a="$s" -v b="$bw" 'BEGIN { exit !(a < b) }'; then bw=$s bc=$c; fi
    done
}

echo
echo "--jobs N: UR5, $CORES cores, stdout to a file, best of 3 by wall time"
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
printf '  %-46s %8s %8s %8s %8s  %s\n' "command" "wall s" "CPU s" "speed-up" "CPU +%" "output"
for verb in "rank" "dyn --christoffel" "ik" "scan --samples $N"; do
    name=${verb%% *}
    set -- $verb
    shift
    label="$name${*:+ $*}"
    best "$tmp/q.$name" "$DHSOLVE" "$name" "$ROBOT" "$@" --jobs 1
    w1=$bw c1=$bc
    cp "$tmp/out" "$tmp/serial"
    printf '  %-46s %8.3f %8.3f %8s %8s\n' "$label --jobs 1 ($(wc -l < "$tmp/serial") records)" "$w1" "$c1" "1.00x" "-"
    j=2
    while [ "$j" -le "$CORES" ]; do
        best "$tmp/q.$name" "$DHSOLVE" "$name" "$ROBOT" "$@" --jobs "$j"
        if cmp -s "$tmp/out" "$tmp/serial"; then same="identical"; else same="DIFFERS"; fi
        awk -v l="$label --jobs $j" -v w="$bw" -v c="$bc" -v w1="$w1" -v c1="$c1" -v s="$same" \
            'BEGIN { printf "  %-46s %8.3f %8.3f %7.2fx %+7.1f%%  %s\n", l, w, c, w1 / w, 100 * (c / c1 - 1), s }'
        j=$((j + 1))
    done
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
