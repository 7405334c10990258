#!/bin/sh
# test_install.sh - `make install` puts the binary, man pages, robots and completion in
# place, and the binary finds its robots by bare name (TAP): into PREFIX=X (the compiled-in directory follows PREFIX), into a DESTDIR
# staging tree and after the tree is moved (the binary looks beside itself first).  builds
# in a copy of $BUILD, so the tree under test is never relinked.
BUILD=${BUILD:-build}
T=$(mktemp -d "${TMPDIR:-/tmp}/dhinst.XXXXXX")
trap 'rm -rf "$T"' EXIT
. "$(dirname "$0")/tap.sh"
here=$(pwd)
san=; [ "$BUILD" = build-san ] && san=1
cp -a "$BUILD" "$T/build"
# make from inside `make test`: a clean make, not the outer one's job server
mk() { env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL make -s -C "$here" BUILD="$T/build" BIN="$T/dhsolve" SANITIZE=$san "$@" >"$T/make.log" 2>&1; }
want=$("${DHSOLVE:-./dhsolve}" fk robots/ur5.dh home)
# a bare robot name from another directory, no $DHSOLVE_ROBOTS
run() { (cd / && env -u DHSOLVE_ROBOTS "$1" fk ur5 home 2>&1); }

if mk install PREFIX="$T/prefix" DESTDIR=; then ok "make install PREFIX=\$tmp after make"; else not_ok "make install PREFIX=\$tmp" "$(tail -5 "$T/make.log")"; fi
check "$(run "$T/prefix/bin/dhsolve")" "$want" "installed binary: fk ur5 home from / (robots beside the binary)"
# alone elsewhere: only the compiled-in directory can find them, so it must be PREFIX's
mkdir "$T/alone" && cp "$T/prefix/bin/dhsolve" "$T/alone/"
check "$(run "$T/alone/dhsolve")" "$want" "the binary copied away finds PREFIX's robots (compiled-in path rebuilt for PREFIX)"
check "$(cat "$T/build/datadir")" "$T/prefix/share/dhsolve" "the build remembers the DATADIR it compiled in"

if mk install PREFIX=/opt/dhsolve-test DESTDIR="$T/stage"; then ok "make install DESTDIR=\$tmp/stage PREFIX=/opt/..."; else not_ok "make install DESTDIR" "$(tail -5 "$T/make.log")"; fi
check "$(run "$T/stage/opt/dhsolve-test/bin/dhsolve")" "$want" "staged binary finds the staged robots (not yet at /opt)"
for f in bin/dhsolve share/man/man1/dhsolve.1 share/man/man5/dhsolve.5 share/dhsolve/robots/ur5.dh \
         share/dhsolve/robots/README share/bash-completion/completions/dhsolve; do
    [ -f "$T/stage/opt/dhsolve-test/$f" ] || miss="$miss $f"
done
check "${miss:-none}" none "staged: binary, both man pages, robots and their README, bash completion"
check "$(grep -c /opt/dhsolve-test/share/dhsolve/robots "$T/stage/opt/dhsolve-test/share/bash-completion/completions/dhsolve")" 1 \
    "the completion looks in the final robot directory"
# $DHSOLVE_ROBOTS comes first: a ur5.dh there that is the planar arm answers for ur5
mkdir "$T/mine" && cp robots/planar2.dh "$T/mine/ur5.dh"
check "$(cd / && DHSOLVE_ROBOTS="$T/mine" "$T/stage/opt/dhsolve-test/bin/dhsolve" fk ur5 0 0 2>&1)" \
    "$("${DHSOLVE:-./dhsolve}" fk robots/planar2.dh 0 0)" "\$DHSOLVE_ROBOTS is searched before the installed robots"
mv "$T/stage/opt/dhsolve-test" "$T/moved"
check "$(run "$T/moved/bin/dhsolve")" "$want" "the installed tree moved elsewhere still finds its robots"
check "$(cd / && env -u DHSOLVE_ROBOTS "$T/moved/bin/dhsolve" fk nosuchrobot home 2>&1; echo "rc $?")" \
    "dhsolve: nosuchrobot: No such file or directory
rc 2" "an unknown bare name is still a plain error"
[ "$failed" -eq 0 ]
