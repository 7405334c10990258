#!/bin/sh
# test_lcm_netns.sh - dhsolve over LCM multicast (udpm), only inside a private network
# namespace that this script creates and always removes (see LCM-TESTING.md §5): no test
# packet, and no IGMP report, can reach a real interface.  ttl=0 on top of that.
#
#   tests/test_lcm_netns.sh        (from the repo root, after make; run by tests/run.sh)
#
# namespace: root with `ip netns` (full run), else `unshare -rn` (a user + network namespace;
# the checks that need a second namespace are skipped), else every multicast check is one
# "ok N - # SKIP" line saying why.  With CI set (CI=1) a missing namespace is a failure.
# Environment: DHSOLVE (./dhsolve), BUILD (build), LCM_TEST_RATE (messages/s, 20000).
# Output: TAP lines, measured figures as "# measure:" comments, the plan "1..N" last.
[ -n "${BASH_VERSION:-}" ] || exec bash "$0" "$@"
set -u
BUILD=${BUILD:-build}
DHSOLVE=${DHSOLVE:-./dhsolve}
TL=$BUILD/tests/test_lcm
PYTYPES=$BUILD/gen/py
PY=.venv/bin/python
[ -x "$PY" ] || PY=python3
GROUP=239.255.76.67
PORT=7667
PREFIX=dhlcm
ROBOT=robots/ur5.dh
NFK=100000          # records through fk --lcm
NSERVE=10000        # requests answered by serve
CI_RUN=0
case "${CI:-}" in ""|0|false) ;; *) CI_RUN=1 ;; esac

exec 3>&1           # TAP goes here, whatever a function's stdout is redirected to
N=0 FAILED=0
ok() { N=$((N + 1)); echo "ok $N - $*" >&3; }
notok() { N=$((N + 1)); FAILED=$((FAILED + 1)); echo "not ok $N - $*" >&3; }
skip() { N=$((N + 1)); echo "ok $N - # SKIP $*" >&3; }
measure() { echo "# measure: $*" >&3; }
note() { echo "# $*" >&3; }
check() { local d=$1; shift; if "$@"; then ok "$d"; else notok "$d"; fi; }
finish() { echo "1..$N" >&3; }

# ---------------------------------------------------------------- mode
MODE=${_DHLCM_MODE:-}
if [ -z "$MODE" ]; then
    why=""
    if ! command -v ip >/dev/null 2>&1; then why="'ip' (iproute2) is not installed"
    elif [ "$(id -u)" -eq 0 ] && ip netns list >/dev/null 2>&1; then MODE=ipnetns
    elif command -v unshare >/dev/null 2>&1 && unshare -rn true 2>/dev/null; then
        _DHLCM_MODE=unshare exec unshare -rn bash "$0" "$@"
    else why="not root, and 'unshare -rn' is not permitted (user namespaces off?)"
    fi
    if [ -z "$MODE" ]; then
        if [ "$CI_RUN" = 1 ]; then notok "cannot create a private network namespace: $why (CI requires it)"
        else skip "LCM multicast tests: cannot create a private network namespace: $why"; fi
        finish; exit 0
    fi
fi
for f in "$DHSOLVE" "$TL"; do
    [ -x "$f" ] || { notok "$f is missing: run make first"; finish; exit 0; }
done

TMP=$(mktemp -d "${TMPDIR:-/tmp}/dhlcm.XXXXXX")
chmod 755 "$TMP"
NS="" EXTRA_NS="" BGPIDS=""
cleanup() {
    local p n
    for p in $BGPIDS; do kill "$p" 2>/dev/null; done
    for n in $NS $EXTRA_NS; do
        for p in $(ip netns pids "$n" 2>/dev/null); do kill -9 "$p" 2>/dev/null; done
        ip netns del "$n" 2>/dev/null
    done
    rm -rf "$TMP"
}
trap cleanup EXIT
trap 'notok "interrupted"; finish; exit 130' INT
trap 'notok "terminated"; finish; exit 143' TERM HUP

if [ "$MODE" = ipnetns ]; then
    nsx() { ip netns exec "$NS" "$@"; }
    nsxe() { exec ip netns exec "$NS" "$@"; }      # `nsxe cmd &`: $! is cmd itself
else
    nsx() { "$@"; }
    nsxe() { exec "$@"; }
fi
# <&0: a background job's stdin is /dev/null unless it is redirected explicitly
bg() { "$@" <&0 & BGPIDS="$BGPIDS $!"; }
# run in the background and wait: traps fire at once (bash defers them for a foreground child)
fg() { "$@" <&0 & local p=$!; BGPIDS="$BGPIDS $p"; wait "$p"; }
field() { grep -o "$1=[^ ]*" "$2" 2>/dev/null | tail -1 | cut -d= -f2; }
wait_for() {    # wait_for SECONDS test-args...
    local i=0 max=$(($1 * 20)); shift
    until test "$@"; do i=$((i + 1)); [ "$i" -gt "$max" ] && return 1; sleep 0.05; done
}
wait_grep() {   # wait_grep SECONDS PATTERN FILE
    local i=0 max=$(($1 * 20))
    until grep -q "$2" "$3" 2>/dev/null; do i=$((i + 1)); [ "$i" -gt "$max" ] && return 1; sleep 0.05; done
}
now_ms() { echo $(( $(date +%s%N) / 1000000 )); }

# ---------------------------------------------------------------- data (no network)
"$TL" gen "$NFK" 20240601 > "$TMP/q.txt"
"$DHSOLVE" fk "$ROBOT" < "$TMP/q.txt" > "$TMP/fk.ref" || { notok "dhsolve fk reference run"; finish; exit 0; }
"$TL" gen 2000 77 3 > "$TMP/qid.txt"
"$DHSOLVE" id "$ROBOT" < "$TMP/qid.txt" > "$TMP/id.ref"

# the Python subscriber, offline: over a file:// log it prints what dhsolve printed
PYOK=0
if [ -d "$PYTYPES/dhsolve" ] && PYTHONPATH="$PYTYPES" "$PY" -c 'import lcm, dhsolve' 2>/dev/null; then PYOK=1; fi
pysub() { PYTHONPATH="$PYTYPES" "$PY" scripts/lcm_sub.py "$@"; }
if [ "$PYOK" = 1 ]; then
    head -2000 "$TMP/q.txt" > "$TMP/q2k.txt"
    r=0
    for v in fk jac rank; do
        "$DHSOLVE" $v "$ROBOT" --lcm="file://$TMP/$v.lcmlog?mode=w" < "$TMP/q2k.txt" > "$TMP/$v.out" &&
        pysub --url "file://$TMP/$v.lcmlog?speed=0" > "$TMP/$v.py" && cmp -s "$TMP/$v.out" "$TMP/$v.py" || r=1
    done
    "$DHSOLVE" sim "$ROBOT" qz 0.2 0 0 0 0 0 --steps 200 --lcm="file://$TMP/sim.lcmlog?mode=w" > "$TMP/sim.out" &&
    pysub --url "file://$TMP/sim.lcmlog?speed=0" > "$TMP/sim.py" && cmp -s "$TMP/sim.out" "$TMP/sim.py" || r=1
    check "python subscriber (file://): prints fk, jac, rank and sim records as dhsolve's stdout, byte for byte" test $r = 0
    # a channel name from the network is printed escaped (ESC, BEL), as dhsolve prints names
    PYTHONPATH="$PYTYPES" "$PY" -c '
import lcm, sys
e = lcm.EventLog(sys.argv[1], "r").read_next_event()
out = lcm.EventLog(sys.argv[2], "w")
out.write_event(e.timestamp, "DHSOLVE_FK\x1b[2J\x07forged", e.data)
out.close()
' "$TMP/fk.lcmlog" "$TMP/esc.lcmlog"
    pysub --url "file://$TMP/esc.lcmlog?speed=0" --channel '.*' --seq > "$TMP/esc.py"
    check "python subscriber --seq: a channel with ESC and BEL is printed as DHSOLVE_FK\\x1b[2J\\x07forged" \
        eval 'grep -qF "DHSOLVE_FK\x1b[2J\x07forged 0 " "$TMP/esc.py" && ! grep -q "$(printf "\033")" "$TMP/esc.py"'
elif [ "$CI_RUN" = 1 ]; then
    notok "python subscriber: '$PY' cannot import lcm and $PYTYPES/dhsolve (make pydeps; make)"
else
    skip "python subscriber: '$PY' cannot import lcm (make pydeps)"
fi

# ---------------------------------------------------------------- namespace
if [ "$MODE" = ipnetns ]; then
    # namespaces of earlier runs that died (their pid is gone)
    for n in $(ip netns list 2>/dev/null | awk '{print $1}' | grep "^$PREFIX-[0-9]*-" || true); do
        pid=${n#"$PREFIX"-}; pid=${pid%%-*}
        if ! kill -0 "$pid" 2>/dev/null; then
            for p in $(ip netns pids "$n" 2>/dev/null); do kill -9 "$p" 2>/dev/null; done
            ip netns del "$n" 2>/dev/null && note "removed the stale namespace $n"
        fi
    done
    NS=$PREFIX-$$-main
    ip netns del "$NS" 2>/dev/null
    if ! ip netns add "$NS"; then NS=""; notok "ip netns add failed"; finish; exit 0; fi
fi
nsx ip link set lo up

RMEM_MAX=$(cat /proc/sys/net/core/rmem_max 2>/dev/null || echo 212992)
RB=$(( RMEM_MAX < 8388608 ? RMEM_MAX : 8388608 ))
RATE=${LCM_TEST_RATE:-20000}
# a stock kernel (rmem_max 208 KiB) holds ~160 small datagrams: pace slower there
# (LCM-TESTING.md §6); this project's machines have 4 MiB
if [ "$RMEM_MAX" -lt 1048576 ] && [ -z "${LCM_TEST_RATE:-}" ]; then
    RATE=5000
    note "net.core.rmem_max=$RMEM_MAX is small: publishing at $RATE msg/s"
fi
URL="udpm://$GROUP:$PORT?ttl=0&recv_buf_size=$RB"
note "mode=$MODE namespace=${NS:-unshare} rmem_max=$RMEM_MAX url=$URL rate=$RATE"

# no multicast route yet: LCM cannot start, and dhsolve says so with status 2
nsx "$DHSOLVE" fk "$ROBOT" qz --lcm="$URL" > /dev/null 2> "$TMP/noroute.err"; r1=$?
nsx timeout 20 "$DHSOLVE" serve "$ROBOT" fk --lcm "$URL" > /dev/null 2> "$TMP/noroute2.err"; r2=$?
check "no multicast route: fk --lcm and serve exit 2 with 'cannot start LCM' (got $r1, $r2)" \
    eval '[ $r1 = 2 ] && [ $r2 = 2 ] && grep -q "cannot start LCM" "$TMP/noroute.err" && grep -q "cannot start LCM" "$TMP/noroute2.err"'

nsx ip route add 224.0.0.0/4 dev lo
links=$(nsx ip -o link show | awk -F': ' '{print $2}' | tr '\n' ' ')
rdev=$(nsx ip route get $GROUP | grep -o 'dev [^ ]*' | awk '{print $2}')
if [ "$links" = "lo " ] && [ "$rdev" = lo ]; then
    ok "isolation: the namespace has only '$links', $GROUP routes via $rdev"
else
    notok "isolation: interfaces '$links', route via '$rdev': no multicast test runs"; finish; exit 0
fi
snmp_rcvbuf() { nsx awk '/^Udp:/ { if (!h) { for (i = 1; i <= NF; i++) c[$i] = i; h = 1 } else print $c["RcvbufErrors"] }' /proc/net/snmp; }

# -------------------------------------- F11, F17: URL options and the channel, checked at start
# (LCM 1.3.1 took ttl=-1 as 255, ttl=99999 as 159, ignored an unknown option, and refused a
# 64-character channel only at the first publish, after the record was printed)
r=0 bad=""
for u in "ttl=-1" "ttl=99999" "recv_buf_size=0" "recv_buffer_size=4096"; do
    nsx "$DHSOLVE" fk "$ROBOT" qz --lcm "udpm://$GROUP:$PORT?$u" > "$TMP/url.out" 2> "$TMP/url.err"; rc=$?
    if [ $rc != 2 ] || [ -s "$TMP/url.out" ] || ! grep -q "LCM: bad URL udpm://$GROUP:$PORT?$u: " "$TMP/url.err"; then r=1; bad="$bad $u(exit $rc)"; fi
done
nsx "$DHSOLVE" fk "$ROBOT" qz --lcm "udpm://$GROUP:0" > "$TMP/url.out" 2> "$TMP/url.err"; rc=$?
grep -q "the port '0' is not a number from 1 to 65535" "$TMP/url.err" && [ $rc = 2 ] || { r=1; bad="$bad port0(exit $rc)"; }
check "F11: udpm ttl=-1, ttl=99999, recv_buf_size=0, an unknown option, port 0: exit 2 and the option named, nothing on stdout${bad:+ (failed:$bad)}" test $r = 0
# serve receives over udpm (its own receiver), file:// and memq:// only; its pattern is checked
nsx timeout 20 "$DHSOLVE" serve "$ROBOT" fk --lcm "mpudpm://$GROUP:$PORT?ttl=0" > /dev/null 2> "$TMP/mp.err"; r1=$?
nsx timeout 20 "$DHSOLVE" serve "$ROBOT" fk --lcm "$URL" --listen 'STATE(' > /dev/null 2> "$TMP/re.err"; r2=$?
check "serve refuses to receive over mpudpm:// (liblcm's receiver) and a bad --listen pattern, exit 2 (got $r1, $r2)" \
    eval '[ $r1 = 2 ] && [ $r2 = 2 ] && grep -q "cannot receive over mpudpm://" "$TMP/mp.err" && grep -q "the channel pattern .STATE(. is not a regular expression" "$TMP/re.err"'
LONGCH=C123456789C123456789C123456789C123456789C123456789C123456789ABCD
nsx "$DHSOLVE" fk "$ROBOT" qz --lcm "$URL" --channel "$LONGCH" > "$TMP/ch.out" 2> "$TMP/ch.err"; rc=$?
check "F17: a 64-character --channel over udpm: exit 2 at start, no record printed (exit $rc)" \
    eval '[ $rc = 2 ] && [ ! -s "$TMP/ch.out" ] && grep -q "the channel name has 64 characters; LCM takes 1 to 63" "$TMP/ch.err"'

# -------------------------------------- 100 000 UR5 records: fk --lcm --rate -> C and Python
rm -f "$TMP/ready.c" "$TMP/ready.py"
bg nsxe timeout 120 "$TL" sub "$URL" DHSOLVE_FK "$NFK" "$TMP/fk.ref" "$TMP/ready.c" > "$TMP/sub.c" 2>&1
csub=$!
if [ "$PYOK" = 1 ]; then
    bg nsxe env PYTHONPATH="$PYTYPES" timeout 150 "$PY" scripts/lcm_sub.py --url "$URL" --channel DHSOLVE_FK \
        --expect "$NFK" --compare "$TMP/fk.ref" --quiet --idle 5 --timeout 140 --ready "$TMP/ready.py" > "$TMP/sub.py" 2>&1
    pyp=$!
fi
wait_for 15 -e "$TMP/ready.c"; [ "$PYOK" = 1 ] && wait_for 15 -e "$TMP/ready.py"
drops0=$(snmp_rcvbuf)
t0=$(now_ms)
fg nsxe timeout 120 "$DHSOLVE" fk "$ROBOT" --lcm="$URL" --rate "$RATE" < "$TMP/q.txt" > "$TMP/fk.lcm.out"; prc=$?
t1=$(now_ms)
wait "$csub"; crc=$?
dt=$((t1 - t0)); [ "$dt" -gt 0 ] || dt=1
drops=$(( $(snmp_rcvbuf) - drops0 ))
measure "fk --lcm --rate $RATE: $NFK records published in ${dt} ms = $((NFK * 1000 / dt)) msg/s; recv_buf_size=$RB; kernel RcvbufErrors +$drops"
measure "C subscriber: $(sed 's/^sub: //' "$TMP/sub.c")"
check "fk --lcm --rate $RATE, $NFK UR5 records: stdout unchanged (byte for byte the run without --lcm)" \
    eval '[ $prc = 0 ] && cmp -s "$TMP/fk.lcm.out" "$TMP/fk.ref"'
check "C subscriber: all $NFK records, seq 0..$((NFK - 1)) once each, every number equal to stdout's (lost $(field lost "$TMP/sub.c"), bad $(field bad "$TMP/sub.c"))" \
    eval '[ $crc = 0 ]'
if [ "$PYOK" = 1 ]; then
    wait "$pyp"; pyrc=$?
    measure "Python subscriber: $(tail -1 "$TMP/sub.py" | sed 's/^lcm_sub.py: //')"
    check "Python subscriber (scripts/lcm_sub.py): all $NFK records, seqs and numbers right (lost $(field lost "$TMP/sub.py"), bad $(field bad "$TMP/sub.py"))" \
        eval '[ $pyrc = 0 ]'
elif [ "$CI_RUN" = 1 ]; then notok "Python subscriber: cannot import lcm"
else skip "Python subscriber: cannot import lcm (make pydeps)"; fi

# the same stream unpaced: measured, not asserted (LCM-TESTING.md §6: never assert zero loss)
rm -f "$TMP/ready.c"
bg nsxe timeout 60 "$TL" sub "$URL" DHSOLVE_FK "$NFK" "$TMP/fk.ref" "$TMP/ready.c" > "$TMP/sub.unpaced" 2>&1
sp=$!
wait_for 15 -e "$TMP/ready.c"
drops0=$(snmp_rcvbuf)
t0=$(now_ms)
fg nsxe timeout 60 "$DHSOLVE" fk "$ROBOT" --lcm="$URL" --quiet < "$TMP/q.txt"
t1=$(now_ms); dt=$((t1 - t0)); [ "$dt" -gt 0 ] || dt=1
wait "$sp"
measure "fk --lcm unpaced: $NFK records in ${dt} ms = $((NFK * 1000 / dt)) msg/s; C subscriber lost $(field lost "$TMP/sub.unpaced") ($(field loss_pct "$TMP/sub.unpaced") %), kernel RcvbufErrors +$(( $(snmp_rcvbuf) - drops0 )), recv_buf_size=$RB"

# -------------------------------------- serve: 10 000 requests, zero loss
start_serve() {     # start_serve NAME ARGS...: serve in the background, wait for its line
    local name=$1; shift
    rm -f "$TMP/$name.err"
    bg nsxe timeout 120 "$DHSOLVE" serve "$ROBOT" "$@" > "$TMP/$name.out" 2> "$TMP/$name.err"
    SERVE=$!
    wait_grep 15 "answers" "$TMP/$name.err"
}
head -"$NSERVE" "$TMP/fk.ref" > "$TMP/fk10k.ref"
if start_serve serve fk --lcm "$URL" --count "$NSERVE"; then
    fg nsxe timeout 120 "$TL" req "$URL" DHSOLVE_STATE DHSOLVE_FK "$NSERVE" 10000 "$TMP/q.txt" "$TMP/fk.ref" "$TMP/ready.req" > "$TMP/req.out" 2>&1; rrc=$?
    wait "$SERVE"; src=$?
    measure "serve fk: $(cat "$TMP/req.out")"
    measure "serve fk: $(tail -1 "$TMP/serve.err")"
    check "serve fk answers $NSERVE requests at 10000/s: zero loss, each answer carries its request's seq and the numbers of stdout (lost $(field lost "$TMP/req.out"))" \
        eval '[ $rrc = 0 ] && [ $src = 0 ] && grep -q "serve: $NSERVE answered, 0 failed, 0 rejected" "$TMP/serve.err"'
    check "serve prints its answers on stdout as well, in request order (= fk's stdout)" cmp -s "$TMP/serve.out" "$TMP/fk10k.ref"
else
    notok "serve did not start: $(tr '\n' ' ' < "$TMP/serve.err")"
fi

# -------------------------------------- malformed packets: counted, serve keeps answering
if start_serve bad fk --lcm "$URL" --count 1000 --quiet; then
    fg nsxe timeout 30 "$TL" inject "$URL" DHSOLVE_STATE > "$TMP/inject.out" 2>&1
    fg nsxe timeout 60 "$TL" req "$URL" DHSOLVE_STATE DHSOLVE_FK 1000 5000 "$TMP/q.txt" "$TMP/fk.ref" "$TMP/ready.req2" > "$TMP/req2.out" 2>&1; rrc=$?
    wait "$SERVE"; src=$?
    measure "serve after injection: $(tail -1 "$TMP/bad.err")"
    check "12 malformed joint states (bad fingerprint, n = INT32_MAX, negative and cut lengths, no NUL, trailing bytes, n != 6, NaN, another robot): each rejected and counted by reason, then 1000 requests answered" \
        eval '[ $rrc = 0 ] && [ $src = 0 ] && grep -q "1000 answered, 0 failed, 12 rejected type=1 size=7 n=2 value=1 robot=1" "$TMP/bad.err" && [ "$(grep -c "rejected a packet" "$TMP/bad.err")" = 10 ]'
    # F10: the robot name of a packet is printed escaped: no escape sequence, no forged line
    check "a robot name with ESC and a newline is reported escaped (ur10\\x1b[31m\\x0aserve: forged), nothing raw" \
        eval 'grep -qF "for robot '"'"'ur10\x1b[31m\x0aserve: forged'"'"', this is '"'"'ur5'"'"'" "$TMP/bad.err" && ! grep -q "^serve: forged" "$TMP/bad.err" && ! grep -q "$(printf "\033")" "$TMP/bad.err"'
else
    notok "serve (malformed) did not start: $(tr '\n' ' ' < "$TMP/bad.err")"
fi

# -------------------------------------- hostile datagrams (issue 17): serve receives udpm itself
# the exact packets of the audit, from a plain socket; liblcm 1.3.1's receiver crashed on
# both (SIGSEGV): serve must stay up and answer afterwards
FP=$(PYTHONPATH="$PYTYPES" python3 -c 'from dhsolve import joint_state_t; print(joint_state_t._get_packed_fingerprint().hex())' 2>/dev/null)
PYSEND='
import socket, struct, sys, time
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)
g = (sys.argv[2], int(sys.argv[3]))
if sys.argv[1] == "f1":
    # a fragment 0 whose offset wraps liblcm'"'"'s uint32 bounds check into a 4 GB memcpy
    s.sendto(struct.pack(">IIIIHH", 0x4C433033, 0, 1000, 0xFFFFFFF0, 0, 2) + b"DHSOLVE_STATE\0" + b"A"*32, g)
else:
    # liblcm keeps datagrams in a 1000 KiB ring: 700 of 2 KiB wrap it and leave, where the
    # next one lands, a NUL after "DHSOLVE_STATE" and a joint state declaring a 2 GB name;
    # then a channel without NUL: data_size 0xFFFFFFFF over those stale bytes
    fill = struct.pack(">II", 0x4C433032, 1) + b"DHSOLVE_STATE\0" + bytes.fromhex(sys.argv[4]) + bytes(16) + struct.pack(">i", 0x7FFFFFF0) + b"B"*2000
    for i in range(700):
        s.sendto(fill, g)
        time.sleep(0.0005)
    time.sleep(0.2)
    s.sendto(struct.pack(">II", 0x4C433032, 2) + b"DHSOLVE_STATE", g)
'
dhsolve_pid() { pgrep -P "$1" | head -1; }
for f in f1 f2; do
    if [ -z "$FP" ]; then notok "$f: the joint_state_t fingerprint (python3 and $PYTYPES) is missing"; continue; fi
    if start_serve $f fk --lcm "$URL" --quiet; then
        fg nsxe timeout 30 python3 -c "$PYSEND" $f $GROUP $PORT "$FP"
        sleep 0.3
        alive=0; kill -0 "$(dhsolve_pid "$SERVE")" 2>/dev/null && alive=1
        fg nsxe timeout 30 "$TL" req "$URL" DHSOLVE_STATE DHSOLVE_FK 100 1000 "$TMP/q.txt" "$TMP/fk.ref" "$TMP/ready.$f" > "$TMP/req.$f" 2>&1; rrc=$?
        p=$(dhsolve_pid "$SERVE"); [ -n "$p" ] && kill -TERM "$p"; wait "$SERVE"; src=$?
        measure "serve after the $f packet: $(tail -1 "$TMP/$f.err")"
        case $f in
        f1) what="F1: the LC03 fragment with offset 0xFFFFFFF0 (liblcm: heap overflow, SIGSEGV)"; want="malformed=1;" ;;
        f2) what="F2: 700 fillers and an LC02 channel without NUL (liblcm: a 4 GB message, SIGSEGV)"; want="701 dropped malformed=1 oversize=700;" ;;
        esac
        check "$what: serve is alive, then answers 100 requests and exits 0 on SIGTERM, the packet counted as dropped (exit $src)" \
            eval '[ $alive = 1 ] && [ $rrc = 0 ] && [ $src = 0 ] && grep -q "serve: 100 answered, 0 failed, 0 rejected, .*$want" "$TMP/$f.err"'
    else
        notok "serve ($f) did not start: $(tr '\n' ' ' < "$TMP/$f.err")"
    fi
done

# a flood of crafted datagrams of every kind (LCM_FLOOD_COUNT, 100000 by default; 10^6 by
# hand): serve keeps answering and its memory stays bounded: the peak RSS (VmHWM) grows by
# less than LCM_RSS_GROWTH_KB over serve's own at start (4.7 MB, more under ASan)
FLOOD=${LCM_FLOOD_COUNT:-100000}
RSS_GROWTH_KB=${LCM_RSS_GROWTH_KB:-4096}
if start_serve flood fk --lcm "$URL" --quiet; then
    sp=$(dhsolve_pid "$SERVE")
    hwm0=$(awk '/^VmHWM/ {print $2}' /proc/$sp/status)
    t0=$(now_ms)
    fg nsxe timeout 600 "$TL" flood "$URL" DHSOLVE_STATE "$FLOOD" > "$TMP/flood.out" 2>&1
    t1=$(now_ms)
    sleep 0.5
    fg nsxe timeout 60 "$TL" req "$URL" DHSOLVE_STATE DHSOLVE_FK 1000 5000 "$TMP/q.txt" "$TMP/fk.ref" "$TMP/ready.flood" > "$TMP/req.flood" 2>&1; rrc=$?
    hwm=$(awk '/^VmHWM/ {print $2}' /proc/$sp/status)
    kill -TERM "$sp"; wait "$SERVE"; src=$?
    measure "flood: $(cat "$TMP/flood.out") in $((t1 - t0)) ms; serve VmHWM ${hwm0} kB before, ${hwm} kB after"
    measure "flood: $(tail -1 "$TMP/flood.err")"
    check "a flood of $FLOOD crafted datagrams (16 kinds): serve alive, peak RSS ${hwm0} -> ${hwm} kB (< +${RSS_GROWTH_KB} kB), then 1000 requests answered (lost $(field lost "$TMP/req.flood"))" \
        eval '[ $rrc = 0 ] && [ $src = 0 ] && [ -n "$hwm" ] && [ $((hwm - hwm0)) -lt "$RSS_GROWTH_KB" ] && grep -q "serve: 1000 answered, 0 failed, [1-9][0-9]* rejected.*dropped.*malformed=" "$TMP/flood.err"'
else
    notok "serve (flood) did not start: $(tr '\n' ' ' < "$TMP/flood.err")"
fi

# F4 and F7: requests far faster than answers into a stdout nobody reads: no queue grows
# (the kernel's socket buffer holds what waits, and its drops are counted), and SIGTERM
# ends serve with status 0 and its count line instead of "Interrupted system call"
rm -f "$TMP/blk"; mkfifo "$TMP/blk"
sleep 60 < "$TMP/blk" & holder=$!; BGPIDS="$BGPIDS $holder"
bg nsxe timeout 120 "$DHSOLVE" serve "$ROBOT" fk --lcm "$URL" > "$TMP/blk" 2> "$TMP/blk.err"
SERVE=$!
if wait_grep 15 answers "$TMP/blk.err"; then
    sp=$(dhsolve_pid "$SERVE")
    hwm0=$(awk '/^VmHWM/ {print $2}' /proc/$sp/status)
    fg nsxe timeout 120 "$TL" flood "$URL" DHSOLVE_STATE 200000 good > "$TMP/blkflood.out" 2>&1
    sleep 0.5
    hwm=$(awk '/^VmHWM/ {print $2}' /proc/$sp/status)
    t0=$(now_ms)
    kill -TERM "$sp"; wait "$SERVE"; src=$?
    t1=$(now_ms)
    kill "$holder" 2>/dev/null
    measure "blocked stdout: $(cat "$TMP/blkflood.out"); serve VmHWM ${hwm0} kB at start, ${hwm} kB after; $(tail -1 "$TMP/blk.err")"
    check "F4: 200000 requests into a blocked stdout: peak RSS ${hwm0} -> ${hwm} kB (< +${RSS_GROWTH_KB} kB), the kernel's drops counted" \
        eval '[ -n "$hwm" ] && [ $((hwm - hwm0)) -lt "$RSS_GROWTH_KB" ] && grep -q "dropped kernel=[1-9]" "$TMP/blk.err"'
    check "F7: SIGTERM to serve blocked on stdout: exit 0 in $((t1 - t0)) ms with the count line (exit $src)" \
        eval '[ $src = 0 ] && [ $((t1 - t0)) -lt 3000 ] && grep -q "stopped by SIGTERM; standard output was blocked" "$TMP/blk.err" && ! grep -q "Interrupted" "$TMP/blk.err"'
else
    notok "serve (blocked stdout) did not start: $(tr '\n' ' ' < "$TMP/blk.err")"
    kill "$holder" 2>/dev/null
fi

# real LCM publishers' fragmented messages (liblcm, and the Python module) come out of
# serve's receiver whole; lcm-logger shares the port with it
rm -f "$TMP/ready.big"
bg nsxe timeout 60 "$TL" bigsub "$URL" BIG 100 200000 "$TMP/ready.big" > "$TMP/bigsub.out" 2>&1
bsp=$!
wait_for 15 -e "$TMP/ready.big"
lp=""
if command -v lcm-logger >/dev/null 2>&1; then
    bg nsxe timeout 60 lcm-logger --lcm-url="$URL" -c BIG -f "$TMP/big.lcmlog" > "$TMP/biglogger.out" 2>&1
    lp=$!
    sleep 0.5
fi
fg nsxe timeout 60 "$TL" bigpub "$URL" BIG 100 200000 50 > "$TMP/bigpub.out" 2>&1
wait "$bsp"; brc=$?
measure "fragmented: $(cat "$TMP/bigpub.out"); $(cat "$TMP/bigsub.out")"
check "100 messages of 200000 bytes (4 LC03 fragments each) from liblcm: all whole through serve's receiver" eval '[ $brc = 0 ]'
if [ -n "$lp" ]; then
    kill -INT "$lp"; wait "$lp"
    nlog=$("$TL" logcount "$TMP/big.lcmlog" BIG 2>/dev/null)
    # (lcm-logger keeps LCM's 30-message queue and writes 200 KB an event: under load it may lose a few)
    check "lcm-logger bound the same port beside serve's receiver and logged the messages ($nlog of 100, at least 90)" test "${nlog:-0}" -ge 90
fi
if [ "$PYOK" = 1 ]; then
    rm -f "$TMP/ready.bigpy"
    bg nsxe timeout 60 "$TL" bigsub "$URL" BIGPY 20 150000 "$TMP/ready.bigpy" > "$TMP/bigsubpy.out" 2>&1
    bsp=$!
    wait_for 15 -e "$TMP/ready.bigpy"
    fg nsxe timeout 60 "$PY" -c '
import lcm, sys, time
lc = lcm.LCM(sys.argv[1])
for i in range(20):
    lc.publish("BIGPY", bytes((i * 31 + k) & 255 for k in range(150000)))
    time.sleep(0.01)
' "$URL"
    wait "$bsp"; brc=$?
    measure "fragmented (python): $(cat "$TMP/bigsubpy.out")"
    check "20 messages of 150000 bytes from the Python lcm module: all whole through serve's receiver" eval '[ $brc = 0 ]'
elif [ "$CI_RUN" = 1 ]; then notok "Python publisher: cannot import lcm"
else skip "Python publisher of fragmented messages: cannot import lcm (make pydeps)"; fi

# -------------------------------------- serve id: dynamics over the wire
if start_serve id id --lcm "$URL" --count 2000 --quiet; then
    fg nsxe timeout 60 "$TL" req "$URL" DHSOLVE_STATE DHSOLVE_ID 2000 10000 "$TMP/qid.txt" "$TMP/id.ref" "$TMP/ready.req3" > "$TMP/req3.out" 2>&1; rrc=$?
    wait "$SERVE"; src=$?
    check "serve id: 2000 joint states (q qd qdd) answered with dynamics_t tau equal to id's stdout (lost $(field lost "$TMP/req3.out"))" \
        eval '[ $rrc = 0 ] && [ $src = 0 ]'
else
    notok "serve id did not start: $(tr '\n' ' ' < "$TMP/id.err")"
fi

# -------------------------------------- SIGTERM and SIGINT stop serve cleanly
for sig in TERM INT; do
    if start_serve sig$sig fk --lcm "$URL" --quiet; then
        fg nsxe timeout 30 "$TL" req "$URL" DHSOLVE_STATE DHSOLVE_FK 100 1000 "$TMP/q.txt" "$TMP/fk.ref" "$TMP/ready.r$sig" > "$TMP/req$sig.out" 2>&1; rrc=$?
        t0=$(now_ms)
        # the signal goes to dhsolve itself, the child of timeout
        kill -"$sig" $(pgrep -P "$SERVE"); wait "$SERVE"; src=$?
        t1=$(now_ms)
        check "SIG$sig stops serve cleanly: exit 0 in $((t1 - t0)) ms, after answering 100 requests" \
            eval '[ $rrc = 0 ] && [ $src = 0 ] && grep -q "serve: 100 answered.*stopped by SIG$sig" "$TMP/sig$sig.err" && [ $((t1 - t0)) -lt 2000 ]'
    else
        notok "serve (SIG$sig) did not start"
    fi
done

# -------------------------------------- lcm-logger records the channel
udp_socks() { nsx cat /proc/net/udp | awk -v p=":$(printf '%04X' $PORT)" '$2 ~ p"$" {n++} END {print n+0}'; }
if command -v lcm-logger >/dev/null 2>&1; then
    before=$(udp_socks)
    # lcm-logger 1.3.1: -l is rejected, use --lcm-url=; it keeps LCM's 30-message queue, so 1000/s
    bg nsxe timeout 60 lcm-logger --lcm-url="$URL" -c DHSOLVE_FK -f "$TMP/capture.lcmlog" > "$TMP/logger.out" 2>&1
    lp=$!
    i=0; while [ "$(udp_socks)" -le "$before" ] && [ $i -lt 200 ]; do sleep 0.05; i=$((i + 1)); done
    sleep 0.3
    head -2000 "$TMP/q.txt" > "$TMP/q2k.txt"
    fg nsxe timeout 60 "$DHSOLVE" fk "$ROBOT" --lcm="$URL" --rate 1000 --quiet < "$TMP/q2k.txt"
    sleep 0.5
    kill -INT "$lp"; wait "$lp"
    fg timeout 60 "$TL" sub "file://$TMP/capture.lcmlog?speed=0" DHSOLVE_FK 2000 "$TMP/fk.ref" "$TMP/ready.log" > "$TMP/logread.out" 2>&1; lrc=$?
    check "lcm-logger records DHSOLVE_FK: the log holds all 2000 records, equal to stdout ($(field unique "$TMP/logread.out")/2000)" \
        eval '[ $lrc = 0 ]'
elif [ "$CI_RUN" = 1 ]; then notok "lcm-logger is not installed (liblcm-bin)"
else skip "lcm-logger is not installed (apt-get install liblcm-bin)"; fi

# -------------------------------------- a failed self-test: exit 2, not LCM's abort
if [ "$MODE" = ipnetns ] && command -v nft >/dev/null 2>&1; then
    F=$PREFIX-$$-fw; EXTRA_NS="$EXTRA_NS $F"
    ip netns add "$F" && ip -n "$F" link set lo up && ip -n "$F" route add 224.0.0.0/4 dev lo &&
    ip netns exec "$F" nft add table inet dhlcm &&
    ip netns exec "$F" nft add chain inet dhlcm input '{ type filter hook input priority 0; }' &&
    ip netns exec "$F" nft add rule inet dhlcm input udp dport "$PORT" drop
    t0=$(now_ms)
    fg ip netns exec "$F" timeout 40 "$DHSOLVE" serve "$ROBOT" fk --lcm "udpm://$GROUP:$PORT?ttl=0" > /dev/null 2> "$TMP/selftest.err"; rc=$?
    t1=$(now_ms)
    check "self-test failure (a firewall drops the group): serve exits 2 after $(( (t1 - t0) / 1000 )) s with 'self-test failed', no abort" \
        eval '[ $rc = 2 ] && grep -q "self-test failed" "$TMP/selftest.err"'
elif [ "$MODE" = ipnetns ] && [ "$CI_RUN" = 1 ]; then
    notok "self-test failure: nft is not installed (make deps installs nftables)"
else
    skip "self-test failure: needs ip netns (root) and nft (nftables)"
fi

# -------------------------------------- the host itself never joined the group
if [ "$MODE" = ipnetns ]; then
    grp=$(printf '%02X%02X%02X%02X' $(echo $GROUP | awk -F. '{print $4, $3, $2, $1}'))
    check "the host namespace never joined $GROUP (no IGMP on a real interface)" eval '! grep -qi "$grp" /proc/net/igmp'
fi

finish
exit 0
