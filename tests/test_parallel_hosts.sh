#!/bin/sh
# test_parallel_hosts.sh - the README's two multi-host GNU parallel lines, run as printed
# there.  three network namespaces made (and always removed) here: two hosts, host1 and
# host2, each with its own sshd (a host key and the client's authorized key made here), its
# own home (where --basefile puts the robot file) and its own /usr/local/bin holding dhsolve
# (installed on each host); and the client, which runs parallel and reaches the hosts over
# two veth pairs that exist only inside these namespaces (no packet reaches a real
# interface).  checks: the output is byte-identical to the serial run, the robot file
# arrives on each host, a bad record behaves as in the serial run, and a host that dies
# mid-stream (every process in its namespace killed) is absorbed by --retries (the same
# bytes) or reported by --halt (message, exit status, joblog).
#
#   sh tests/test_parallel_hosts.sh        (from the repo root, after make; tests/run.sh)
#
# needs root (ip netns, mount), sshd (openssh-server), ssh, parallel, rsync (--basefile):
# without one of them the test is one "# SKIP" line saying which.  TAP on stdout.
DHSOLVE=${DHSOLVE:-./dhsolve}
PREFIX=dhpar
NREC=${PARALLEL_HOSTS_RECORDS:-150000}   # 17.9 MB: five blocks of 4M
. "$(dirname "$0")/tap.sh"

# the README's two multi-host lines (README.md, "Over cores and machines"), as printed there
CMD='parallel --pipe --keep-order --block 4M -S 4/host1,4/host2,: --basefile robots/ur5.dh --retries 3 --joblog jobs.txt dhsolve rank robots/ur5.dh < q.txt > out.txt'
CMD_HALT='parallel --pipe --keep-order --block 4M -S 4/host1,4/host2,: --basefile robots/ur5.dh --halt soon,fail=1 --joblog jobs.txt dhsolve rank robots/ur5.dh < q.txt > out.txt'

why=""
if [ "$(id -u)" -ne 0 ]; then why="not root (ip netns and mount need it)"
elif ! command -v ip > /dev/null 2>&1 || ! ip netns list > /dev/null 2>&1; then why="'ip netns' is unavailable (iproute2)"
elif [ ! -x /usr/sbin/sshd ]; then why="/usr/sbin/sshd is not installed (Debian package openssh-server, make deps)"
else
    for c in ssh ssh-keygen parallel rsync unshare; do
        command -v "$c" > /dev/null 2>&1 || { why="$c is not installed (make deps)"; break; }
    done
fi
if [ -n "$why" ]; then
    skip "GNU parallel over two ssh hosts in network namespaces" "$why"
    echo "1..$n"
    exit 0
fi
[ -x "$DHSOLVE" ] || { not_ok "$DHSOLVE is missing: run make first"; echo "1..$n"; exit 1; }
# the hosts get a copy of the program itself: a wrapper (make memcheck's) would not run there
if ! head -c 4 "$DHSOLVE" | grep -q ELF; then
    skip "GNU parallel over two ssh hosts in network namespaces" "$DHSOLVE is not a binary to install on the hosts"
    echo "1..$n"
    exit 0
fi

tmp=$(mktemp -d "${TMPDIR:-/tmp}/dhpar.XXXXXX")
C=$PREFIX-$$-c H1=$PREFIX-$$-h1 H2=$PREFIX-$$-h2
# every process in the namespace killed at once (on a host: sshd, the sessions, dhsolve)
kill_ns() { for p in $(ip netns pids "$1" 2> /dev/null); do kill -9 "$p" 2> /dev/null; done; }
cleanup() {
    for ns in $C $H1 $H2; do kill_ns "$ns"; ip netns del "$ns" 2> /dev/null; done
    rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM HUP

# namespaces of earlier runs that died (their pid is gone)
for ns in $(ip netns list | awk '{print $1}' | grep "^$PREFIX-[0-9]*-" || true); do
    pid=${ns#"$PREFIX"-}; pid=${pid%%-*}
    kill -0 "$pid" 2> /dev/null && continue
    kill_ns "$ns"; ip netns del "$ns" 2> /dev/null && echo "# removed the stale namespace $ns"
done

# ---------------------------------------------------------------- network: client <-> host1, host2
# each veth is created inside the namespaces (ip -n ... peer ... netns): never in the real one
up=1
for ns in $C $H1 $H2; do ip netns add "$ns" && ip -n "$ns" link set lo up || up=0; done
for i in 1 2; do
    eval h=\$H$i
    ip -n "$C" link add "h$i" type veth peer name client netns "$h" &&
    ip -n "$C" addr add "10.231.$i.1/24" dev "h$i" && ip -n "$C" link set "h$i" up &&
    ip -n "$h" addr add "10.231.$i.2/24" dev client && ip -n "$h" link set client up || up=0
done
links() { ip -n "$1" -o link show | awk -F': ' '{ sub(/@.*/, "", $2); print $2 }' | sort | tr '\n' ' '; }
holds "isolation: the client has only lo, h1 and h2, each host only lo and its link to the client; none in the real namespace" \
    '[ $up = 1 ] && [ "$(links "$C")" = "h1 h2 lo " ] && [ "$(links "$H1")" = "client lo " ] &&
     [ "$(links "$H2")" = "client lo " ] && ! ip -o link show | awk -F": " "{ print \$2 }" | grep -qE "^(client|h1|h2)(@|\$)"'

# ---------------------------------------------------------------- keys, sshd on each host
ssh-keygen -q -t ed25519 -N '' -C dhpar-client -f "$tmp/client_key"
cp "$tmp/client_key.pub" "$tmp/authorized_keys"
: > "$tmp/known_hosts"
cat > "$tmp/ssh_config" << EOF
Host host1 host2
    User root
    IdentityFile $tmp/client_key
    IdentitiesOnly yes
    UserKnownHostsFile $tmp/known_hosts
    GlobalKnownHostsFile /dev/null
    StrictHostKeyChecking yes
    BatchMode yes
    ConnectTimeout 5
Host host1
    HostName 10.231.1.2
    HostKeyAlias host1
Host host2
    HostName 10.231.2.2
    HostKeyAlias host2
EOF
for i in 1 2; do
    d=$tmp/host$i
    mkdir -p "$d/home" "$d/bin"
    cp "$DHSOLVE" "$d/bin/dhsolve"
    ssh-keygen -q -t ed25519 -N '' -C "host$i" -f "$d/host_key"
    echo "host$i $(cut -d' ' -f1,2 "$d/host_key.pub")" >> "$tmp/known_hosts"
    cat > "$d/sshd_config" << EOF
ListenAddress 10.231.$i.2
HostKey $d/host_key
AuthorizedKeysFile $tmp/authorized_keys
PermitRootLogin prohibit-password
PasswordAuthentication no
KbdInteractiveAuthentication no
UsePAM no
StrictModes no
PidFile none
PrintMotd no
MaxStartups 100
MaxSessions 100
EOF
done
# a host: its own mount namespace with a private /run (sshd's /run/sshd), home and
# /usr/local/bin, and sshd in the foreground (-D) logging to its sshd.log
start_host() {
    eval h=\$H$1
    : > "$tmp/host$1/sshd.log"
    ip netns exec "$h" unshare -m --propagation private sh -c '
        mount -t tmpfs -o mode=755 dhpar /run && mkdir -m 755 /run/sshd &&
        mount --bind "$1/home" /root && mount --bind "$1/bin" /usr/local/bin &&
        exec /usr/sbin/sshd -D -e -f "$1/sshd_config"' sh "$tmp/host$1" 2> "$tmp/host$1/sshd.log" &
    t=0
    until grep -q "Server listening" "$tmp/host$1/sshd.log"; do
        t=$((t + 1)); [ $t -gt 100 ] && return 1; sleep 0.1
    done
}
# run in the client: the local jobs (":") find dhsolve on PATH as well; parallel's ~/.parallel
# goes to a home of the client's own
client() { ip netns exec "$C" env HOME="$tmp/client/home" PATH="$tmp/client/bin:$PATH" PARALLEL_SSH="ssh -F $tmp/ssh_config" "$@"; }
mkdir -p "$tmp/client/bin" "$tmp/client/home" "$tmp/client/work/robots"
cp "$DHSOLVE" "$tmp/client/bin/dhsolve"
cp robots/ur5.dh "$tmp/client/work/robots/"
reach=1
for i in 1 2; do
    start_host $i || reach=0
    client ssh -F "$tmp/ssh_config" "host$i" 'echo "$HOME $(command -v dhsolve)"' > "$tmp/reach$i" 2>&1 || reach=0
done
holds "ssh from the client reaches host1 and host2 by key (known host keys), each with dhsolve on PATH" \
    '[ $reach = 1 ] && [ "$(cat "$tmp/reach1" "$tmp/reach2")" = "$(printf "/root /usr/local/bin/dhsolve\n/root /usr/local/bin/dhsolve")" ]'
if [ $reach = 0 ]; then
    for i in 1 2; do sed "s/^/# host$i: /" "$tmp/reach$i" "$tmp/host$i/sshd.log"; done
    echo "1..$n"; exit 1
fi

# ---------------------------------------------------------------- the README's lines
readme=$(awk '/^```/ { f = !f; next } f && /-S 4\/host1/ { l = $0; while (l ~ /\\$/) { sub(/ *\\$/, "", l); getline c; sub(/^ */, " ", c); l = l c } sub(/ *#.*/, "", l); print l }' README.md)
check "$readme" "$(printf '%s\n%s' "$CMD" "$CMD_HALT")" "README.md's multi-host lines are the two commands this test runs"

awk -v n="$NREC" 'BEGIN { srand(20261217); for (i = 1; i <= n; i++)
        for (k = 1; k <= 6; k++) printf "%.17g%s", (2 * rand() - 1) * 3.14159, k < 6 ? " " : "\n" }' > "$tmp/client/work/q.txt"
"$DHSOLVE" rank robots/ur5.dh < "$tmp/client/work/q.txt" > "$tmp/serial"
holds "the serial run gives one record per input record" '[ "$(wc -l < "$tmp/serial")" -eq "$NREC" ]'

W=$tmp/client/work
run() { (cd "$W" && rm -f out.txt jobs.txt && client sh -c "$1" 2> "$tmp/err"); }
# run CMD in the background; kill host1 once its dhsolve has read 1 MB of a block
run_kill() {
    run "$1" & job=$!
    killed=0 rchar=0
    t=0
    while [ $killed = 0 ] && [ $t -lt 600 ] && kill -0 $job 2> /dev/null; do
        for p in $(ip netns pids "$H1" 2> /dev/null); do
            [ "$(cat /proc/$p/comm 2> /dev/null)" = dhsolve ] || continue
            rchar=$(awk '$1 == "rchar:" { print $2 }' /proc/$p/io 2> /dev/null)
            [ "${rchar:-0}" -ge 1048576 ] && { kill_ns "$H1"; killed=1; break; }
        done
        t=$((t + 1)); sleep 0.02
    done
    wait $job
}
joblog() { awk -F'\t' 'NR > 1 { print $2 }' "$W/jobs.txt" | LC_ALL=C sort | uniq -c | awk '{ printf "%s%s x%s", s, $2, $1; s = ", " }'; }

run "$CMD"; rc=$?
hosts=$(joblog)
nblocks=$(( $(wc -l < "$W/jobs.txt") - 1 ))
holds "the README's line: exit 0 and the output byte-identical to the serial run (exit $rc)" \
    '[ $rc = 0 ] && cmp -s "$tmp/serial" "$W/out.txt"'
holds "its blocks ran on host1, host2 and the client itself (jobs.txt: $hosts)" \
    '[ "$(awk -F"\t" "NR > 1 { print \$2 }" "$W/jobs.txt" | LC_ALL=C sort -u | tr "\n" " ")" = ": host1 host2 " ]'
holds "--basefile put robots/ur5.dh in each host's home, byte for byte" \
    'cmp -s robots/ur5.dh "$tmp/host1/home/robots/ur5.dh" && cmp -s robots/ur5.dh "$tmp/host2/home/robots/ur5.dh"'

# a bad record fails its block on every host alike: after the tries, the last one's output
# and message, and parallel's exit status is the number of failed blocks
cp "$W/q.txt" "$tmp/q.big"
head -1000 "$tmp/q.big" | awk 'NR == 500 { print "0 0 zero 0 0 0"; next } 1' > "$W/q.txt"
"$DHSOLVE" rank robots/ur5.dh < "$W/q.txt" > "$tmp/serial.bad" 2> "$tmp/serial.bad.err"; src=$?
run "$CMD"; rc=$?
holds "a bad record (line 500 of 1000, one block): exit $rc (one failed block; serial dhsolve $src), out.txt and the message as the serial run's, once" \
    '[ $src = 1 ] && [ $rc = 1 ] && cmp -s "$tmp/serial.bad" "$W/out.txt" && cmp -s "$tmp/serial.bad.err" "$tmp/err" &&
     [ "$(awk -F"\t" "NR > 1" "$W/jobs.txt" | wc -l)" = 1 ]'
mv "$tmp/q.big" "$W/q.txt"

# host1 dies with blocks running: --retries runs them again on host2 and the client
run_kill "$CMD"; rc=$?
hosts=$(joblog)
holds "host1 killed mid-stream (its dhsolve $rchar bytes into a block), --retries 3: exit 0, the output still byte-identical (exit $rc)" \
    '[ $killed = 1 ] && [ $rc = 0 ] && cmp -s "$tmp/serial" "$W/out.txt"'
holds "... and parallel says nothing about it: stderr empty, jobs.txt has each block's last try only, all exit 0, none on host1 ($hosts)" \
    '[ ! -s "$tmp/err" ] && [ "$(awk -F"\t" "NR > 1 && \$7 == 0 && \$2 != \"host1\"" "$W/jobs.txt" | wc -l)" = "$nblocks" ] &&
     [ "$(wc -l < "$W/jobs.txt")" = $((nblocks + 1)) ]'

# host1 back, then dead again: --halt soon,fail=1 reports the block that died and stops
start_host 1
run_kill "$CMD_HALT"; rc=$?
got=$(wc -c < "$W/out.txt")
holds "host1 killed mid-stream (its dhsolve $rchar bytes into a block), --halt soon,fail=1: exit non-zero ($rc), 'parallel: This job failed:' and the command on stderr" \
    '[ $killed = 1 ] && [ $rc != 0 ] && grep -A1 "^parallel: This job failed:" "$tmp/err" | grep -qx "dhsolve rank robots/ur5.dh"'
holds "... jobs.txt names host1 and the block's exit status ($(awk -F'\t' '$2 == "host1" { printf "%s exit %s; ", $1, $7 }' "$W/jobs.txt"))" \
    'awk -F"\t" "\$2 == \"host1\" && \$7 != 0 { f = 1 } END { exit !f }" "$W/jobs.txt"'
# (the blocks that were done are printed, the dead one's part too: out.txt has holes)
holds "... and out.txt is short of the serial output ($got of $(wc -c < "$tmp/serial") bytes): the exit status says to run again" \
    '[ "$got" -lt "$(wc -c < "$tmp/serial")" ]'

echo "1..$n"
[ "$failed" -eq 0 ]
