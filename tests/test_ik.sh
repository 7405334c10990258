#!/bin/sh
# test_ik.sh - inverse kinematics from the command line (TAP).
# FK -> IK -> FK round trips on every robot in robots/ at 1000 random reachable poses
# (the configurations of `scan --samples 1000 --seed 7`, i.e. uniform inside the file's
# limits): a pose counts as solved when ik says ok and fk of its q gives the target back
# within 1e-9 on the task rows ik uses (all 16 entries of T for six task rows; the position
# x y z for arms with fewer than six joints; x y for the planar arms' `task x y`); the
# returned q must lie inside the limits. success rate, residuals and iterations are TAP
# comments; ur5, puma560 and panda must reach 99 %, every robot 95 %.
# then: unreachable targets (ok 0, the stream goes on, exit status 1, <stdin>:N message),
# bad targets (exit 1, the stream stops), target forms, seeds, options, completion.
# (the ik examples of man/dhsolve.1 run in tests/test_man_examples.py.)
D=${DHSOLVE:-./dhsolve}
T=$(mktemp -d "${TMPDIR:-/tmp}/dhik.XXXXXX")
trap 'rm -rf "$T"' EXIT
. "$(dirname "$0")/tap.sh"

# ---- round trips ----
for R in robots/*.dh; do
    name=$(basename "$R" .dh)
    info=$("$D" info "$R" --format json 2>/dev/null)
    nq=$(printf '%s' "$info" | sed 's/.*"n":\([0-9]*\).*/\1/')
    task=$(printf '%s' "$info" | sed 's/.*"task":"\([^"]*\)".*/\1/')
    # the entries of T that ik matches (1-based): T14 T24 T34 are 4 8 12
    if [ "$task" = "x y" ]; then cols="4 8"
    elif [ "$nq" -lt 6 ]; then cols="4 8 12"
    else cols="1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16"; fi
    "$D" scan "$R" --samples 1000 --seed 7 --format plain | cut -d' ' -f1-"$nq" > "$T/q"
    "$D" fk "$R" < "$T/q" > "$T/T" 2>/dev/null
    "$D" ik "$R" < "$T/T" > "$T/ik" 2>"$T/err"
    rc=$?
    cut -d' ' -f1-"$nq" "$T/ik" | "$D" fk "$R" --limits error > "$T/T2" 2>"$T/lim"
    lim=$?
    # limits: every solution inside them (--limits error stops at the first outside)
    [ "$lim" -eq 0 ] && ok "$name: every ik solution is inside the joint limits" \
        || not_ok "$name: every ik solution is inside the joint limits" "$(head -1 "$T/lim")"
    want=99
    case "$name" in ur5|puma560|panda) ;; *) want=95 ;; esac
    paste -d' ' "$T/T" "$T/T2" "$T/ik" | awk -v nq="$nq" -v cols="$cols" -v name="$name" -v want="$want" -v rc="$rc" '
        BEGIN { nc = split(cols, c, " ") }
        {
            d = 0
            for (k = 1; k <= nc; k++) { x = $(c[k]) - $(16 + c[k]); if (x < 0) x = -x; if (x > d) d = x }
            okf = $(32 + nq + 1); res = $(32 + nq + 2); it = $(32 + nq + 3)
            if (okf == 1 && d <= 1e-9) { good++; rs[good] = res; if (res > rmax) rmax = res; if (d > dmax) dmax = d }
            else if (okf == 1) wrong++
            else failed++
            its += it
            if (it > itmax) itmax = it
        }
        END {
            # median residual of the solved ones (insertion sort is fine for 1000)
            for (i = 2; i <= good; i++) { v = rs[i]; j = i - 1; while (j > 0 && rs[j] > v) { rs[j + 1] = rs[j]; j-- }; rs[j + 1] = v }
            med = good ? rs[int((good + 1) / 2)] : 0
            printf "# %s: %d/%d solved (%.1f %%), %d not reached, %d said ok but missed; residual median %.3g max %.3g, max |dT| %.3g; iterations mean %.1f max %d\n", \
                name, good, NR, 100 * good / NR, failed + 0, wrong + 0, med, rmax, dmax, its / NR, itmax
            pass = NR == 1000 && 100 * good >= want * NR && wrong == 0 && (failed == 0 ? rc == 0 : rc == 1)
            printf "%s - %s: fk -> ik -> fk round trips at 1000 random poses >= %d %%, no false ok, exit status %s\n", \
                pass ? "ok" : "not ok", name, want, failed ? "1 (some not reached)" : "0"
        }' > "$T/line"
    grep '^#' "$T/line"
    line=$(grep -v '^#' "$T/line")
    case "$line" in
        ok*) ok "${line#ok - }" ;;
        *) not_ok "${line#not ok - }" "exit status $rc" "$(head -3 "$T/err")" ;;
    esac
done

# ---- unreachable targets ----
U=robots/ur5.dh
far="1 0 0 2 0 1 0 0 0 0 1 0 0 0 0 1"
"$D" fk "$U" home > "$T/home"
{ cat "$T/home"; echo "$far"; cat "$T/home"; } | "$D" ik "$U" > "$T/out" 2>"$T/err"
rc=$?
check "$rc" 1 "ur5: an unreachable target gives exit status 1"
check "$(wc -l < "$T/out" | tr -d ' ')" 3 "ur5: every record is output, the unreachable one too (the stream goes on)"
check "$(sed -n 2p "$T/out" | cut -d' ' -f7)" 0 "ur5: the unreachable record says ok 0"
check "$(sed -n '1p;3p' "$T/out" | cut -d' ' -f7 | tr '\n' ' ')" "1 1 " "ur5: the records around it say ok 1"
case "$(cat "$T/err")" in
    "<stdin>:2: target not reached: residual "*"the target is out of reach") ok "ur5: the message names the line and says out of reach" ;;
    *) not_ok "ur5: the message names the line and says out of reach" "got: $(cat "$T/err")" ;;
esac
check "$(grep -c . "$T/err")" 1 "ur5: one message, for the unreachable record only"
res=$(sed -n 2p "$T/out" | cut -d' ' -f8)
awk -v r="$res" 'BEGIN { exit !(r > 1 && r < 1.2) }' && ok "ur5: its residual is the distance left (about 1.08 m from the reach of 1 m)" \
    || not_ok "ur5: its residual is the distance left" "got $res"
out=$(echo "$far" | "$D" ik "$U" --format json 2>/dev/null)
case "$out" in
    '{"q":['*'],"ok":false,"residual":'*',"iterations":'*'}') ok "ur5: json keys q ok residual iterations, ok false" ;;
    *) not_ok "ur5: json keys q ok residual iterations, ok false" "got $out" ;;
esac
# the planar arm reaches 1.8 at most; position targets
out=$(echo "1.7 0.3 0" | "$D" ik robots/planar2.dh --pose position 2>/dev/null); rc=$?
check "$rc $(echo "$out" | cut -d' ' -f3)" "0 1" "planar2: a position target inside the reach is solved"
out=$(echo "2 0 0" | "$D" ik robots/planar2.dh --pose position 2>"$T/err"); rc=$?
check "$rc $(echo "$out" | cut -d' ' -f3)" "1 0" "planar2: a position target beyond the reach fails (ok 0, exit 1)"
# stretched toward it: q = 0 0, residual 0.2
echo "$out" | awk '{ exit !($1 * $1 < 1e-12 && $2 * $2 < 1e-12 && $4 > 0.1999 && $4 < 0.2001) }' \
    && ok "planar2: the nearest configuration is the stretched arm, residual 0.2" || not_ok "planar2: stretched arm, residual 0.2" "got $out"
grep -q "is singular" "$T/err" && ok "planar2: the message says the nearest configuration is singular" \
    || not_ok "planar2: the message says singular" "got $(cat "$T/err")"
# far below the base: puma560 fails (the arm stretched down is beyond q2's limit -45 deg)
out=$(echo "0 0 -1.5" | "$D" ik robots/puma560.dh --pose position 2>/dev/null); rc=$?
check "$rc $(echo "$out" | cut -d' ' -f7)" "1 0" "puma560: a target 1.5 m below the base fails"
# inside the sphere the arm sweeps, but nearer the shoulder than the prismatic joint's
# lower limit (q3 >= 0.3048 m): stanford fails at that limit, and says so
out=$(echo "0.05 0.154 0.45" | "$D" ik robots/stanford.dh --pose position 2>"$T/err"); rc=$?
check "$rc $(echo "$out" | cut -d' ' -f3,7)" "1 0.3048 0" "stanford: a target nearer than q3's lower limit fails with q3 at 0.3048"
case "$(cat "$T/err")" in
    *"is not singular"*"has q3 at a limit: out of reach inside the joint limits") ok "stanford: the message names q3 at its limit" ;;
    *) not_ok "stanford: the message names q3 at its limit" "got $(cat "$T/err")" ;;
esac

# ---- bad targets: the record fails, the stream stops ----
printf '%s\n%s\n%s\n' "$(cat "$T/home")" "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 2" "$(cat "$T/home")" | "$D" ik "$U" > "$T/out" 2>"$T/err"
rc=$?
check "$rc $(wc -l < "$T/out" | tr -d ' ')" "1 1" "a last row other than 0 0 0 1 fails the record and stops the stream"
check "$(cat "$T/err")" "<stdin>:2: the last row of T is not 0 0 0 1" "its message"
printf '%s\n%s\n%s\n' "$(cat "$T/home")" "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 2" "$(cat "$T/home")" | "$D" ik "$U" --keep-going > "$T/out" 2>/dev/null
check "$? $(wc -l < "$T/out" | tr -d ' ')" "1 2" "--keep-going: the records after a bad target are solved"
echo "2 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1" | "$D" ik "$U" > /dev/null 2>"$T/err"
check "$? $(cut -c1-55 "$T/err")" "1 <stdin>:1: the rotation part of T is not a rotation (|R" "a scaled rotation is not a pose"
echo "1 0 0 0 0 1 0" | "$D" ik "$U" > /dev/null 2>"$T/err"
check "$? $(cat "$T/err")" "1 <stdin>:1: expected 16 or 22 values, got 7" "a record of the wrong length"
echo "0.4 0.1 0.3 0 0 0 0" | "$D" ik "$U" --pose quat > /dev/null 2>"$T/err"
check "$? $(cat "$T/err")" "1 <stdin>:1: the quaternion is zero" "a zero quaternion"

# ---- target forms, seeds, options ----
# home: R = [[0 1 0] [1 0 0] [0 0 -1]], a half turn about (1, 1, 0)/sqrt 2
p=$(cut -d' ' -f4,8,12 "$T/home")
"$D" ik "$U" $p 0 0.7071067811865476 0.7071067811865476 0 --pose quat | cut -d' ' -f1-6 | "$D" fk "$U" > "$T/T2"
paste -d' ' "$T/home" "$T/T2" | awk '{ for (k = 1; k <= 16; k++) { d = $k - $(16 + k); if (d * d > 1e-18) exit 1 } }' \
    && ok "--pose quat (x y z qw qx qy qz) reaches fk's pose" || not_ok "--pose quat reaches fk's pose" "$(cat "$T/T2")"
"$D" ik "$U" $p --pose position | cut -d' ' -f1-6 | "$D" fk "$U" | cut -d' ' -f4,8,12 > "$T/p2"
awk -v a="$p" '{ split(a, w, " "); for (k = 1; k <= 3; k++) { d = $k - w[k]; if (d * d > 1e-18) exit 1 } }' "$T/p2" \
    && ok "--pose position reaches the position" || not_ok "--pose position reaches the position" "$(cat "$T/p2")"
out=$("$D" ik "$U" $(cat "$T/home") home)
check "$(echo "$out" | cut -d' ' -f7,9)" "1 0" "a seed at the solution: ok in 0 iterations"
check "$(echo "$out" | cut -d' ' -f1-6)" "0 -1.5707963267948966 1.5707963267948966 -1.5707963267948966 -1.5707963267948966 0" "... and q is the seed"
# home is 0 -90 90 -90 -90 0 (deg); a seed a degree off converges to it, q out in degrees too
out=$("$D" ik "$U" $(cat "$T/home") 1 -89 89 -91 -90 1 --deg)
echo "$out" | awk '{ w[1] = 0; w[2] = -90; w[3] = 90; w[4] = -90; w[5] = -90; w[6] = 0;
                     for (k = 1; k <= 6; k++) { d = $k - w[k]; if (d * d > 1e-14) exit 1 }; exit !($7 == 1) }' \
    && ok "--deg: the seed in degrees, q out in degrees, the solution next to the seed" || not_ok "--deg seed" "got $out"
a=$("$D" ik "$U" < "$T/T" 2>/dev/null | md5sum)
b=$("$D" ik "$U" < "$T/T" 2>/dev/null | md5sum)
check "$a" "$b" "the same input gives the same output (fixed seed)"
"$D" fk "$U" 0.1 0.2 0.3 0.4 0.5 0.6 > "$T/one"
a=$("$D" ik "$U" --seed 5 < "$T/one")
b=$(cat "$T/home" "$T/one" | "$D" ik "$U" --seed 5 | tail -1)
check "$a" "$b" "an answer does not depend on the records before it"
out=$(echo "$far" | "$D" ik "$U" --restarts 0 --iterations 5 2>/dev/null | cut -d' ' -f9)
# five named configurations, at most 5 iterations each
awk -v i="$out" 'BEGIN { exit !(i <= 25) }' && ok "--restarts 0 --iterations 5 bound the work ($out iterations)" \
    || not_ok "--restarts 0 --iterations 5 bound the work" "got $out"
out=$("$D" fk "$U" 0.1 0.2 0.3 0.4 0.5 0.6 | "$D" ik "$U" --residual 1e-3 | cut -d' ' -f8)
awk -v r="$out" 'BEGIN { exit !(r <= 1e-3 && r > 1e-13) }' && ok "--residual 1e-3 stops early (residual $out)" \
    || not_ok "--residual 1e-3 stops early" "got $out"
"$D" ik "$U" --tol 1e-3 < /dev/null 2>"$T/err"
check "$?" 2 "--tol does not apply to ik (usage error)"
"$D" ik "$U" --pose euler < /dev/null 2>/dev/null
check "$?" 2 "--pose euler is a usage error"
"$D" fk "$U" --residual 1e-3 home > /dev/null 2>&1
check "$?" 2 "--residual applies to ik only"
# a Cartesian arm (three coordinates): fk's six-row pose, matched on the position rows
out=$("$D" fk robots/ppp.dh 0.1 0.2 0.3 | "$D" ik robots/ppp.dh)
echo "$out" | awk '{ exit !(($1 - 0.1)^2 + ($2 - 0.2)^2 + ($3 - 0.3)^2 < 1e-18 && $4 == 1) }' \
    && ok "ppp: a Cartesian arm solves fk's pose (position rows)" || not_ok "ppp: fk's pose" "got $out"

# dhsolve on PATH, as the completion and the user call it
bin=$(cd "$(dirname "$D")" && pwd)/$(basename "$D")
mkdir "$T/bin" && ln -s "$bin" "$T/bin/dhsolve"

# ---- bash completion (scripts/dhsolve.bash, without the bash-completion package) ----
if command -v bash > /dev/null 2>&1; then
    cat > "$T/comp.bash" <<'EOS'
source scripts/dhsolve.bash
comp() { COMP_WORDS=("$@"); COMP_CWORD=$((${#COMP_WORDS[@]} - 1)); COMPREPLY=(); _dhsolve; echo "${COMPREPLY[*]}"; }
comp dhsolve i
comp dhsolve ik robots/ur5.
comp dhsolve ik robots/ur5.dh h
comp dhsolve ik robots/ur5.dh --po
comp dhsolve ik robots/ur5.dh --pose ""
comp dhsolve scan robots/planar2.dh --range ""
comp dhsolve fk --format = json robots/puma560.dh q
DHSOLVE_ROBOTS=$PWD/robots comp dhsolve fk pand
EOS
    PATH="$T/bin:$PATH" bash "$T/comp.bash" > "$T/comp" 2>&1
    check "$(sed -n 1p "$T/comp" | tr ' ' '\n' | sort | tr '\n' ' ')" "id ident ik import info " "completion: verbs from dhsolve --help"
    check "$(sed -n 2p "$T/comp")" "robots/ur5.dh" "completion: robot files"
    check "$(sed -n 3p "$T/comp")" "home" "completion: the robot's named configurations"
    check "$(sed -n 4p "$T/comp")" "--pose" "completion: options from dhsolve --help"
    check "$(sed -n 5p "$T/comp")" "matrix quat position" "completion: option values"
    check "$(sed -n 6p "$T/comp")" "q1= q2=" "completion: --range coordinates of the robot"
    check "$(sed -n 7p "$T/comp")" "qz qr qn qs" "completion: skips options and their values (--format = json)"
    check "$(sed -n 8p "$T/comp")" "panda" "completion: bare names from \$DHSOLVE_ROBOTS"
fi

echo "1..$n"
