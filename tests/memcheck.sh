#!/bin/sh
# DHSOLVE=tests/memcheck.sh (make memcheck): run dhsolve under valgrind memcheck.  the exit
# status and both streams stay the program's; a report goes to $MEMCHECK_DIR/vg.PID (lines
# '==PID== ...' only when memcheck found something: an invalid access, a use of
# uninitialised memory, a definite leak).
bin=${MEMCHECK_BIN:-./dhsolve}
# with standard output closed valgrind's own files would take its descriptor: run plain
[ -e /proc/$$/fd/1 ] || exec "$bin" "$@"
exec valgrind -q --leak-check=full --errors-for-leak-kinds=definite --show-leak-kinds=definite \
    --suppressions="${MEMCHECK_SUPP:-$(dirname "$0")/memcheck.supp}" \
    --log-file="${MEMCHECK_DIR:-/tmp}/vg.%p" "$bin" "$@"
