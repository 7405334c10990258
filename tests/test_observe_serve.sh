#!/bin/sh
# test_observe_serve.sh - serve ROBOT observe over LCM udpm, inside a private user + network
# namespace (unshare -rn, loopback only, ttl=0; LCM-TESTING.md): joint states t q qd tau
# published by a python LCM publisher are answered with the r that observe prints for the
# same records on stdin.  TAP; skipped (one line saying why) without a namespace or the
# python lcm module.
[ -n "${BASH_VERSION:-}" ] || exec bash "$0" "$@"
set -u
DHSOLVE=${DHSOLVE:-./dhsolve}
BUILD=${BUILD:-build}
PY=.venv/bin/python
[ -x "$PY" ] || PY=python3
N=0 FAILED=0
ok() { N=$((N + 1)); echo "ok $N - $*"; }
notok() { N=$((N + 1)); FAILED=$((FAILED + 1)); echo "not ok $N - $*"; }
if [ -z "${_OBS_NS:-}" ]; then
    if ! unshare -rn true 2>/dev/null; then echo "ok 1 - # SKIP serve observe: 'unshare -rn' is not permitted"; echo "1..1"; exit 0; fi
    if ! "$PY" -c 'import lcm' 2>/dev/null; then echo "ok 1 - # SKIP serve observe: python lcm is missing (make pydeps)"; echo "1..1"; exit 0; fi
    _OBS_NS=1 exec unshare -rn bash "$0" "$@"
fi
ip link set lo up
ip route add 239.0.0.0/8 dev lo 2>/dev/null
TMP=$(mktemp -d "${TMPDIR:-/tmp}/dhobs.XXXXXX")
trap 'kill $SP 2>/dev/null; rm -rf "$TMP"' EXIT
URL='udpm://239.255.76.67:7671?ttl=0'
ROBOT=robots/planar2.dh
# the states: planar2 under an external torque (0.5, -0.3) from sim, told a zero tau
"$DHSOLVE" sim "$ROBOT" 0.3 0.2 0 0 --torque 0.5,-0.3 --time 0.2 | awk '{print $1, $2, $3, $4, $5, 0, 0}' > "$TMP/rec.txt"
"$DHSOLVE" observe "$ROBOT" < "$TMP/rec.txt" > "$TMP/want.txt"
NREC=$(wc -l < "$TMP/rec.txt")
timeout 30 "$DHSOLVE" serve "$ROBOT" observe --lcm "$URL" --count "$NREC" > "$TMP/got.txt" 2> "$TMP/serve.err" &
SP=$!
for i in $(seq 50); do grep -q answers "$TMP/serve.err" 2>/dev/null && break; sleep 0.1; done
PYTHONPATH=$BUILD/gen/py "$PY" - "$URL" "$TMP/rec.txt" <<'PYEOF'
import sys, time, lcm
from dhsolve import joint_state_t
lc = lcm.LCM(sys.argv[1])
for k, line in enumerate(open(sys.argv[2])):
    v = [float(x) for x in line.split()]
    m = joint_state_t()
    m.utime = k; m.seq = k; m.robot = 'planar2'; m.t = v[0]; m.n = 2; m.nqd = 2; m.nqdd = 0; m.ntau = 2
    m.q = v[1:3]; m.qd = v[3:5]; m.qdd = []; m.tau = v[5:7]
    lc.publish('DHSOLVE_STATE', m.encode())
    time.sleep(0.001)
PYEOF
wait $SP; rc=$?
if [ $rc = 0 ] && cmp -s "$TMP/want.txt" "$TMP/got.txt"; then
    ok "serve planar2 observe: $NREC joint states over udpm answered with observe's r, byte for byte"
else
    notok "serve observe: exit $rc, $(wc -l < "$TMP/got.txt") of $NREC answers; $(tail -2 "$TMP/serve.err" | tr '\n' ' ')"
fi
echo "1..$N"
[ "$FAILED" = 0 ]
