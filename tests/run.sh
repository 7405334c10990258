#!/bin/sh
# run every test program; each prints TAP lines (ok N / not ok N).  the last line of
# this script totals them: "N passed, M failed".  a program that exits non-zero
# without reporting a failure counts as one failure.
BUILD=${BUILD:-build}
export DHSOLVE=${DHSOLVE:-./dhsolve}
export CMOCKA_MESSAGE_OUTPUT=TAP
PY=.venv/bin/python
[ -x "$PY" ] || PY=python3
pass=0 fail=0 skip=0
log=$(mktemp)
trap 'rm -f "$log"' EXIT
for t in "$BUILD"/tests/test_* tests/test_*.sh tests/test_*.py; do
    [ -e "$t" ] || continue
    case "$t" in *.d|*.o) continue ;; esac
    case "$t" in
        *.py) "$PY" "$t" >"$log" 2>&1 ;;
        *.sh) sh "$t" >"$log" 2>&1 ;;
        *) [ -x "$t" ] || continue; "$t" >"$log" 2>&1 ;;
    esac
    rc=$?
    # "# SKIP" lines (TAP directives; cmocka writes "not ok N # SKIP") count as neither
    s=$(grep -c '^\(not \)\?ok .*# SKIP' "$log")
    p=$(grep '^ok ' "$log" | grep -vc '# SKIP')
    f=$(grep '^not ok ' "$log" | grep -vc '# SKIP')
    if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then
        f=1
        echo "not ok - $t exited with status $rc"
    fi
    grep '^not ok ' "$log" | grep -v '# SKIP' | sed "s|^|$t: |"
    [ "$f" -gt 0 ] && tail -20 "$log" | grep -v '^ok ' | sed 's/^/    /'
    printf '%-40s %4d passed, %d failed%s\n' "$t" "$p" "$f" "$([ "$s" -gt 0 ] && echo ", $s skipped")"
    grep '# SKIP' "$log" | sed "s|^|    |"
    pass=$((pass + p)) fail=$((fail + f)) skip=$((skip + s))
done
[ "$skip" -gt 0 ] && echo "$skip skipped (each named above)"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
