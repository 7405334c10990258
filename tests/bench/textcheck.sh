#!/bin/sh
# textcheck.sh - the text path changed, the bytes did not: fk, jac, rank, dyn, id and fd of an
# old and a new dhsolve over the same random records (UR5 and Panda, plain, csv and json),
# compared byte for byte.  records: uniform in [-pi, pi] as %.17g, a tenth of them with
# exact zeros, tiny rounding noise and whole numbers mixed in (the formatter's other paths).
#
#   OLD=/path/to/old/dhsolve NEW=./dhsolve [N=100000] sh tests/bench/textcheck.sh
set -eu
OLD=${OLD:?set OLD to the dhsolve to compare against}
NEW=${NEW:-./dhsolve}
N=${N:-100000}
tmp=$(mktemp -d "${TMPDIR:-/tmp}/dhtext.XXXXXX")
trap 'rm -rf "$tmp"' EXIT INT TERM
# gen N COLS SEED: N records of COLS values
gen() {
    awk -v n="$1" -v c="$2" -v seed="$3" 'BEGIN {
        srand(seed)
        for (i = 0; i < n; i++) {
            line = ""
            for (j = 0; j < c; j++) {
                r = rand()
                if (r < 0.03) x = 0
                else if (r < 0.06) x = (rand() - 0.5) * 1e-17
                else if (r < 0.09) x = int(rand() * 7) - 3
                else x = (2 * rand() - 1) * 3.141592653589793
                line = line (j ? " " : "") sprintf("%.17g", x)
            }
            print line
        }
    }'
}
fail=0
for robot in ur5 panda; do
    nq=$("$NEW" info "robots/$robot.dh" -f plain 2>/dev/null | awk '$1 == "coordinates" { print $2 }')
    [ -n "$nq" ] || nq=$([ "$robot" = panda ] && echo 7 || echo 6)
    gen "$N" "$nq" 1 > "$tmp/q"
    gen "$N" "$((2 * nq))" 2 > "$tmp/qq"
    gen "$N" "$((3 * nq))" 3 > "$tmp/qqq"
    for verb in fk jac rank dyn id fd; do
        case $verb in fk|jac|rank) in=q ;; dyn) in=qq ;; *) in=qqq ;; esac
        for fmt in plain csv json; do
            st_old=0 st_new=0
            "$OLD" "$verb" "robots/$robot.dh" -f "$fmt" --keep-going < "$tmp/$in" > "$tmp/old" 2> "$tmp/olderr" || st_old=$?
            "$NEW" "$verb" "robots/$robot.dh" -f "$fmt" --keep-going < "$tmp/$in" > "$tmp/new" 2> "$tmp/newerr" || st_new=$?
            if cmp -s "$tmp/old" "$tmp/new" && cmp -s "$tmp/olderr" "$tmp/newerr" && [ "$st_old" = "$st_new" ]; then
                printf '  same  %-6s %-5s %-5s %7d lines, %9d bytes, exit %d\n' "$robot" "$verb" "$fmt" \
                    "$(wc -l < "$tmp/new")" "$(wc -c < "$tmp/new")" "$st_new"
            else
                printf '  DIFF  %-6s %-5s %-5s (exit %s / %s)\n' "$robot" "$verb" "$fmt" "$st_old" "$st_new"
                cmp "$tmp/old" "$tmp/new" | head -1 || true
                fail=1
            fi
        done
    done
done
[ "$fail" = 0 ] && echo "textcheck: all outputs byte-identical over $N records" || echo "textcheck: outputs differ"
exit "$fail"
