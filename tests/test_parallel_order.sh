#!/bin/sh
# test_parallel_order.sh - GNU parallel spreads a dhsolve stream over processes and, with
# --keep-order, gives the records back in input order: the output is byte-identical to the
# serial run.  small blocks (--block 64k) cut the stream into many pieces, more jobs than
# cores make them finish out of order.  fixed-seed records; TAP on stdout.
DHSOLVE=${DHSOLVE:-./dhsolve}
ROBOT=robots/ur5.dh
. "$(dirname "$0")/tap.sh"

if ! command -v parallel > /dev/null 2>&1; then
    skip "GNU parallel keeps the order" "GNU parallel is not installed (Debian package parallel, make deps)"
    echo "1..$n"
    exit 0
fi
tmp=$(mktemp -d "${TMPDIR:-/tmp}/dhorder.XXXXXX")
trap 'rm -rf "$tmp"' EXIT INT TERM
export TMPDIR="$tmp"

# 20000 records of 6 joint values, and a comment and a blank line now and then
awk 'BEGIN { srand(20240611); for (i = 1; i <= 20000; i++) {
        if (i % 997 == 0) print "# a comment"; if (i % 1009 == 0) print "";
        for (k = 1; k <= 6; k++) printf "%.17g%s", (2 * rand() - 1) * 3.14159, k < 6 ? " " : "\n" } }' > "$tmp/q"
"$DHSOLVE" fk "$ROBOT" < "$tmp/q" > "$tmp/serial"
holds "the serial run gives one record per input record" \
    '[ "$(wc -l < "$tmp/serial")" -eq 20000 ]'

parallel --pipe --keep-order --block 64k -j 4 "$DHSOLVE" fk "$ROBOT" < "$tmp/q" > "$tmp/p1"
holds "parallel --pipe --keep-order --block 64k -j 4: byte-identical to the serial run" \
    'cmp -s "$tmp/serial" "$tmp/p1"'

parallel --pipe --keep-order --block 4M -j 2 "$DHSOLVE" fk "$ROBOT" < "$tmp/q" > "$tmp/p2"
holds "parallel --pipe --keep-order --block 4M -j 2: byte-identical to the serial run" \
    'cmp -s "$tmp/serial" "$tmp/p2"'

parallel --pipepart -a "$tmp/q" --keep-order --block 64k -j 4 "$DHSOLVE" fk "$ROBOT" > "$tmp/p3"
holds "parallel --pipepart -a FILE --keep-order -j 4: byte-identical to the serial run" \
    'cmp -s "$tmp/serial" "$tmp/p3"'

parallel --pipe --keep-order --block 64k -j 4 "$DHSOLVE" jac "$ROBOT" --format json < "$tmp/q" > "$tmp/p4"
"$DHSOLVE" jac "$ROBOT" --format json < "$tmp/q" > "$tmp/serial.json"
holds "jac --format json through parallel: byte-identical to the serial run" \
    'cmp -s "$tmp/serial.json" "$tmp/p4"'

# without --keep-order the same records come back, in the order the jobs finish
parallel --pipe --block 64k -j 4 "$DHSOLVE" fk "$ROBOT" < "$tmp/q" > "$tmp/p5"
holds "without --keep-order: the same records (sorted outputs equal)" \
    '[ "$(sort "$tmp/p5" | cksum)" = "$(sort "$tmp/serial" | cksum)" ]'

echo "1..$n"
[ "$failed" -eq 0 ]
