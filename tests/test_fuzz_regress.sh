#!/bin/sh
# test_fuzz_regress.sh - replay through the program what the fuzzers found (tests/fuzz/regress:
# inputs that once crashed, leaked or hung, named TARGET-<sha1>) and the fuzz corpus
# (tests/fuzz/corpus/TARGET): no input may crash dhsolve or break its output contract.
#   robotfile inputs: dhsolve info FILE exits 0 (stdout not empty) or 3 (one line
#     'FILE:LINE:COL: message', stdout empty); a robot that loads evaluates fk --all, jac
#     and rank at q = 0 with exit 0 (or 1: 'X is not finite', numbers that overflow).
#   record inputs: dhsolve fk|rank tests/fuzz/record.dh < FILE exits 0 or 1, every line on
#     stderr is about a record ('<stdin>:LINE: '), stdout is whole lines.
# REPLAY_CORPUS_MAX limits how many corpus inputs of each target are replayed (default all).
D=${DHSOLVE:-./dhsolve}
T=$(mktemp -d "${TMPDIR:-/tmp}/dhfuzz.XXXXXX")
trap 'rm -rf "$T"' EXIT
. "$(dirname "$0")/tap.sh"

# prints nothing when FILE keeps the contract, else why not
robotfile() {
    f=$1
    "$D" info "$f" </dev/null >"$T/out" 2>"$T/err"
    rc=$?
    case $rc in
    0) [ -s "$T/out" ] || { echo "info: exit 0 and no output"; return; }
       nq=$(sed -n 's/^coordinates *//p' "$T/out")
       zeros=$(awk -v n="$nq" 'BEGIN { for (i = 0; i < n; i++) printf "0 "; print "" }')
       for v in "fk --all" jac rank; do
           # shellcheck disable=SC2086
           echo "$zeros" | "$D" $v "$f" -f plain --limits ignore >"$T/out" 2>"$T/err2"
           r=$?
           # a robot whose numbers overflow a double says so about the record (exit 1)
           [ "$r" = 1 ] && [ "$(wc -l <"$T/err2")" = 1 ] && grep -q '^<stdin>:1: .* is not finite' "$T/err2" && continue
           [ "$r" = 0 ] || { echo "$v at q = 0: exit $r: $(head -c 200 "$T/err2")"; return; }
       done ;;
    3) [ -s "$T/out" ] && { echo "exit 3 with output on stdout"; return; }
       [ "$(wc -l <"$T/err")" = 1 ] || { echo "exit 3, $(wc -l <"$T/err") lines on stderr"; return; }
       grep -q "^$f:[0-9][0-9]*:[0-9][0-9]*: ." "$T/err" || { echo "exit 3: $(head -c 200 "$T/err")"; return; } ;;
    *) echo "info: exit $rc: $(head -c 200 "$T/err")" ;;
    esac
}

record() {
    f=$1
    for v in "fk --deg" rank; do
        # shellcheck disable=SC2086
        "$D" $v tests/fuzz/record.dh -f plain --keep-going <"$f" >"$T/out" 2>"$T/err"
        rc=$?
        [ "$rc" = 0 ] || [ "$rc" = 1 ] || { echo "$v: exit $rc: $(head -c 200 "$T/err")"; return; }
        bad=$(grep -cv '^<stdin>:[0-9][0-9]*: ' "$T/err")
        [ "$bad" = 0 ] || { echo "$v: stderr: $(grep -v '^<stdin>:[0-9]*: ' "$T/err" | head -c 200)"; return; }
        if [ -s "$T/out" ] && [ "$(tail -c 1 "$T/out" | od -An -c | tr -d ' ')" != '\n' ]; then
            echo "$v: last record not whole"; return
        fi
    done
}

# urdf inputs: dhsolve import FILE (both conventions) exits 0 with a robot file that loads
#   and that urdf writes back, or 3 with one line 'FILE: message' and stdout empty
urdf() {
    f=$1
    for c in standard modified; do
        "$D" import "$f" --convention $c </dev/null >"$T/imp.dh" 2>"$T/err"
        rc=$?
        case $rc in
        0) "$D" info "$T/imp.dh" >/dev/null 2>"$T/err2" || { echo "import ($c): its robot file does not load: $(head -c 200 "$T/err2")"; return; }
           "$D" urdf "$T/imp.dh" >/dev/null 2>"$T/err2" || { echo "import ($c) | urdf: $(head -c 200 "$T/err2")"; return; } ;;
        3) [ -s "$T/imp.dh" ] && { echo "import ($c): exit 3 with output on stdout"; return; }
           [ "$(wc -l <"$T/err")" = 1 ] || { echo "import ($c): exit 3, $(wc -l <"$T/err") lines on stderr"; return; }
           grep -q "^$f: ." "$T/err" || { echo "import ($c): exit 3: $(head -c 200 "$T/err")"; return; } ;;
        *) echo "import ($c): exit $rc: $(head -c 200 "$T/err")"; return ;;
        esac
    done
}

target_of() { b=${1##*/}; echo "${b%%-*}"; }

# every input that once broke something is one test
for f in tests/fuzz/regress/*; do
    [ -f "$f" ] || continue
    t=$(target_of "$f")
    case $t in
    robotfile|record|urdf) why=$($t "$f") ;;
    *) continue ;;   # targets of modules the binary cannot be fed directly (lcm: tests/test_lcm*)
    esac
    if [ -z "$why" ]; then ok "regress $f"; else not_ok "regress $f" "$why"; fi
done

# the corpus: one test per target
for t in robotfile record urdf; do
    dir=tests/fuzz/corpus/$t
    [ -d "$dir" ] || continue
    count=0 failed=0 first=
    for f in "$dir"/*; do
        [ -f "$f" ] || continue
        [ -n "$REPLAY_CORPUS_MAX" ] && [ "$count" -ge "$REPLAY_CORPUS_MAX" ] && break
        count=$((count + 1))
        why=$($t "$f")
        if [ -n "$why" ]; then failed=$((failed + 1)); [ -n "$first" ] || first="$f: $why"; fi
    done
    if [ "$failed" = 0 ]; then ok "corpus $dir: $count inputs replayed"
    else not_ok "corpus $dir: $failed of $count inputs break the contract" "$first"; fi
done
echo "1..$n"
