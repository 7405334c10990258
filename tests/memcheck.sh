#!/bin/sh
# DHSOLVE=tests/memcheck.sh (make memcheck): run dhsolve under valgrind memcheck.  the exit
# status and both streams stay the program's; a report goes to $MEMCHECK_DIR/vg.PID
# (empty when memcheck found nothing: no invalid access, no use of uninitialised memory,
# no definite leak).
exec valgrind -q --leak-check=full --errors-for-leak-kinds=definite --show-leak-kinds=definite \
    --log-file="${MEMCHECK_DIR:-/tmp}/vg.%p" "${MEMCHECK_BIN:-./dhsolve}" "$@"
