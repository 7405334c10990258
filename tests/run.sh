#!/bin/sh
# run every test program; each prints TAP lines (ok N / not ok N).  the last line of
# this script totals them: "N passed, M failed".  a program that exits non-zero
# without reporting a failure counts as one failure.
BUILD=${BUILD:-build}
export DHSOLVE=${DHSOLVE:-./dhsolve}
export CMOCKA_MESSAGE_OUTPUT=TAP
PY=.venv/bin/python
[ -x "$PY" ] || PY=python3
pass=0 fail=0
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
    p=$(grep -c '^ok ' "$log")
    f=$(grep -c '^not ok ' "$log")
    if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then
        f=1
        echo "not ok - $t exited with status $rc"
    fi
    grep '^not ok ' "$log" | sed "s|^|$t: |"
    [ "$f" -gt 0 ] && tail -20 "$log" | grep -v '^ok ' | sed 's/^/    /'
    printf '%-40s %4d passed, %d failed\n' "$t" "$p" "$f"
    pass=$((pass + p)) fail=$((fail + f))
done
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
