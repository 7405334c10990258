#!/bin/sh
# test_scan.sh - scan finds the UR5's three singularity families (TAP).
# the reference is the closed form (UR5 standard DH: a2 = -0.425, a3 = -0.39225, d5 = 0.09465)
#   det J = a2 a3 s3 s5 (a2 c2 + a3 c23 + d5 s234)
# wrist s5 = 0, elbow s3 = 0, shoulder a2 c2 + a3 c23 + d5 s234 = 0. scan classifies from
# the geometry of the joint axes (src/ik.h), never from these formulas, so they check it:
# every sample classified singular satisfies the factor of each class it is given, and
# the three families all occur. plain layout: q1..q6 manipulability sigma_min rank class x y z.
D=${DHSOLVE:-./dhsolve}
U=robots/ur5.dh
T=$(mktemp -d "${TMPDIR:-/tmp}/dhscan.XXXXXX")
trap 'rm -rf "$T"' EXIT
. "$(dirname "$0")/tap.sh"
# the factors of a plain scan line of the UR5, and the class bits: one line per sample
FACTORS='function abs(x) { return x < 0 ? -x : x }
{ s5 = abs(sin($5)); s3 = abs(sin($3)); sh = abs(-0.425 * cos($2) - 0.39225 * cos($2 + $3) + 0.09465 * sin($2 + $3 + $4))
  c = $10; w = c % 2; e = int(c / 2) % 2; s = int(c / 4) % 2; o = int(c / 8) % 2 }'

# ---- closed form of |det J| against the manipulability scan prints ----
"$D" scan "$U" --samples 2000 --seed 11 > "$T/all"
awk "$FACTORS"'{ d = abs(0.425 * 0.39225 * sin($3) * sin($5) * (-0.425 * cos($2) - 0.39225 * cos($2 + $3) + 0.09465 * sin($2 + $3 + $4)));
       r = abs($7 - d) / (d > 1e-300 ? d : 1); if (r > worst) worst = r }
     END { printf "# max relative difference of manipulability and |a2 a3 s3 s5 (a2 c2 + a3 c23 + d5 s234)|: %.3g over %d samples\n", worst, NR;
           exit !(NR == 2000 && worst < 1e-9) }' "$T/all" > "$T/msg"
rc=$?; cat "$T/msg"
[ $rc -eq 0 ] && ok "manipulability = |det J| = the closed form at 2000 random samples" || not_ok "manipulability = the closed form"

# ---- exact singularities on a grid (default tol 1e-10): singular <=> a factor vanishes ----
P=3.141592653589793
"$D" scan "$U" qz --range q2=-$P:$P --range q3=-$P:$P --range q4=-$P:$P --range q5=-$P:$P --grid 9 > "$T/grid"
check "$(wc -l < "$T/grid" | tr -d ' ')" 6561 "a 9-point grid over four coordinates is 6561 samples"
awk "$FACTORS"'{ sing = $9 < 6; zero = (s5 < 1e-9) + (s3 < 1e-9) + (sh < 1e-9) > 0
       if (sing != zero) bad++
       if (sing && ((w && s5 >= 1e-9) || (e && s3 >= 1e-9) || (s && sh >= 1e-9) || o || c == 0)) wrong++
       if (sing) { ns++; fw += w; fe += e; fs += s } }
     END { printf "# grid: %d singular of %d; wrist %d, elbow %d, shoulder %d (a sample may be in several)\n", ns, NR, fw, fe, fs
           exit !(bad == 0 && wrong == 0 && fw && fe && fs) }' "$T/grid" > "$T/msg"
rc=$?; cat "$T/msg"
[ $rc -eq 0 ] && ok "grid: rank < 6 exactly where a closed-form factor vanishes, each class's factor is zero, all three families" \
    || not_ok "grid: singular <=> a factor vanishes, classes right"

# ---- near singularities at random (--tol 1e-4): each class given satisfies its factor ----
"$D" scan "$U" --samples 100000 --seed 3 --tol 1e-4 --singular-only > "$T/near"
awk "$FACTORS"'{ if ((w && s5 > 0.05) || (e && s3 > 0.05) || (s && sh > 0.05) || o || c == 0) wrong++
       if (c == 1) nw++; if (c == 2) ne++; if (c == 4) nsh++
       m = s5 < s3 ? s5 : s3; m = m < sh ? m : sh; if (m > worst) worst = m }
     END { printf "# --tol 1e-4: %d near-singular samples of 100000: wrist only %d, elbow only %d, shoulder only %d; largest least factor %.3g\n", NR, nw, ne, nsh, worst
           exit !(NR > 0 && wrong == 0 && nw >= 10 && ne >= 10 && nsh >= 10) }' "$T/near" > "$T/msg"
rc=$?; cat "$T/msg"
[ $rc -eq 0 ] && ok "random, --tol 1e-4 --singular-only: every sample's classes have factors below 0.05; wrist, elbow and shoulder each found" \
    || not_ok "random near-singular samples classified by their factors"

# the named singular samples of ur5.dh
check "$("$D" scan "$U" wrist --format json | sed 's/.*"rank":\([0-9]*\),"class":\([0-9]*\),"singularity":"\([^"]*\)".*/\1 \2 \3/')" \
    "5 1 wrist" "wrist (q5 = 0): rank 5, class wrist"
check "$("$D" scan "$U" elbow --format json | sed 's/.*"rank":\([0-9]*\),"class":\([0-9]*\),"singularity":"\([^"]*\)".*/\1 \2 \3/')" \
    "5 2 elbow" "elbow (q3 = 0): rank 5, class elbow"
check "$("$D" scan "$U" qz --format json | sed 's/.*"class":\([0-9]*\),"singularity":"\([^"]*\)".*/\1 \2/')" \
    "3 elbow+wrist" "qz: elbow and wrist at once"
check "$("$D" scan "$U" home --format json | sed 's/.*"rank":\([0-9]*\),"class":\([0-9]*\),"singularity":"\([^"]*\)".*/\1 \2 \3/')" \
    "6 0 none" "home: not singular"
# arm over the base: q2 = -90, q3 = 0, q4 = -90 puts the wrist point on axis 1
check "$("$D" scan "$U" 0 -90 0 -90 -90 0 --deg --format json | sed 's/.*"rank":\([0-9]*\),"class":\([0-9]*\).*/\1 \2/')" \
    "4 6" "arm straight up: rank 4, shoulder and elbow"

# ---- other arms ----
# planar2: the x y rows drop rank at q2 = 0; the classes are for six-joint arms: other
out=$("$D" scan robots/planar2.dh --range q2=0 --grid 3 --singular-only | cut -d' ' -f5,6 | sort -u)
check "$out" "1 8" "planar2: straight arm singular on task x y, class other (8)"
# puma560: spherical wrist; q5 = 0 is the wrist family
check "$("$D" scan robots/puma560.dh 0.3 0.5 -1 0.2 0 0.4 --format json | sed 's/.*"class":\([0-9]*\),"singularity":"\([^"]*\)".*/\1 \2/')" \
    "1 wrist" "puma560: q5 = 0 is a wrist singularity"

# ---- layout, options ----
check "$("$D" scan "$U" --samples 1 --format csv | head -1)" "q1,q2,q3,q4,q5,q6,manipulability,sigma_min,rank,class,p1,p2,p3" "csv header"
case "$("$D" scan "$U" --samples 1 --format json)" in
    '{"q":['*'],"manipulability":'*',"sigma_min":'*',"rank":6,"class":0,"singularity":"none","p":['*']}') ok "json keys" ;;
    *) not_ok "json keys" ;;
esac
check "$("$D" scan "$U" qz --range q2=0:2 --range q3=0:1 --grid 3 | cut -d' ' -f2,3 | tr '\n' ';')" \
    "0 0;0 0.5;0 1;1 0;1 0.5;1 1;2 0;2 0.5;2 1;" "grid: the first varying coordinate changes slowest"
a=$("$D" scan "$U" --samples 50 --seed 9 | md5sum); b=$("$D" scan "$U" --samples 50 --seed 9 | md5sum)
check "$a $("$D" scan "$U" --samples 50 --seed 9 | wc -l | tr -d ' ')" "$b 50" "--seed: the same samples every run"
c=$("$D" scan "$U" --samples 50 --seed 10 | md5sum)
[ "$a" != "$c" ] && ok "another --seed, other samples" || not_ok "another --seed, other samples"
"$D" scan robots/puma560.dh --samples 2000 | awk '{ pi = 3.141592653589793
    if ($1 < -160 * pi / 180 || $1 > 160 * pi / 180 || $2 < -45 * pi / 180 || $2 > 225 * pi / 180 || $3 < -225 * pi / 180 || $3 > 45 * pi / 180) bad++ }
    END { exit bad > 0 || NR != 2000 }' && ok "samples stay inside the file's limits (puma560)" || not_ok "samples inside the limits"
"$D" scan "$U" --samples 3 > /dev/null 2> "$T/err"
check "$(wc -c < "$T/err" | tr -d ' ')" 0 "no progress bar when stderr is not a terminal"
if command -v script > /dev/null 2>&1; then
    script -qfec "$D scan $U --samples 20000 > /dev/null" /dev/null > "$T/tty" 2>&1
    grep -q 'scan \[#' "$T/tty" && ok "a progress bar on stderr when it is a terminal" || not_ok "a progress bar on a terminal"
fi
"$D" scan "$U" --range q7=0:1 < /dev/null > /dev/null 2>&1
check "$?" 2 "--range of a coordinate the robot lacks: usage error"
"$D" scan "$U" --range q2=1:0 < /dev/null > /dev/null 2>&1
check "$?" 2 "--range LO > HI: usage error"
"$D" scan "$U" --grid 3 --samples 3 < /dev/null > /dev/null 2>&1
check "$?" 2 "--grid and --samples together: usage error"
"$D" fk "$U" --singular-only home > /dev/null 2>&1
check "$?" 2 "--singular-only applies to scan only"

echo "1..$n"
