#!/bin/sh
# tests/fuzz/run.sh SECONDS BUILD TARGET... - run each libFuzzer target for SECONDS (make fuzz).
# the working corpus of target fuzz_NAME is BUILD/corpus/NAME, seeded from
# tests/fuzz/corpus/NAME and (robot files) robots/, tests/bad/, tests/good/ and tests/warn/,
# (records) tests/bad/*.txt.
# a crash, leak, timeout or out-of-memory input is copied to tests/fuzz/regress/NAME-<sha1>
# (tests/test_fuzz_regress.sh replays those through ./dhsolve) and the run fails.
# FUZZ_MERGE=1 merges the new inputs that add coverage into tests/fuzz/corpus/NAME.
# prints one summary line per target (executions, cov: and ft: as libFuzzer counts them),
# then "N passed, M failed" over the targets, as tests/run.sh does for the suite (.ci/run).
secs=${1:?seconds}; build=${2:?build dir}; shift 2
fail=0 npass=0 nfail=0
for bin in "$@"; do
    name=${bin##*/fuzz_}
    work=$build/corpus/$name
    art=$build/artifacts/$name
    mkdir -p "$work" "$art" "tests/fuzz/corpus/$name"
    case $name in
        robotfile) cp robots/*.dh tests/bad/*.dh tests/good/*.dh tests/warn/*.dh "$work"/ 2>/dev/null ;;
        record) cp tests/bad/*.txt "$work"/ 2>/dev/null ;;
        lcm) ;;   # tests/fuzz/corpus/lcm holds encoded joint states
        urdf) cp tests/urdf/*.urdf tests/bad/*.urdf "$work"/ 2>/dev/null ;;
    esac
    dict=
    [ -f "tests/fuzz/$name.dict" ] && dict=-dict=tests/fuzz/$name.dict
    log=$build/fuzz_$name.log
    # shellcheck disable=SC2086
    "$bin" -max_total_time="$secs" -max_len=16384 -timeout=10 -rss_limit_mb=2048 \
        -print_final_stats=1 -artifact_prefix="$art/" $dict "$work" "tests/fuzz/corpus/$name" >"$log" 2>&1
    rc=$?
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
    speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log")
    last=$(grep -E '^#[0-9]+' "$log" | tail -1)
    cov=$(printf '%s' "$last" | sed -n 's/.*cov: \([0-9]*\).*/\1/p')
    ft=$(printf '%s' "$last" | sed -n 's/.*ft: \([0-9]*\).*/\1/p')
    corp=$(printf '%s' "$last" | sed -n 's/.*corp: \([0-9]*\/[0-9]*[a-zA-Z]*\).*/\1/p')
    found=0
    for a in "$art"/*; do
        [ -f "$a" ] || continue
        sum=$(sha1sum "$a" | cut -c1-16)
        cp "$a" "tests/fuzz/regress/$name-$sum"
        echo "fuzz_$name: $(basename "$a") -> tests/fuzz/regress/$name-$sum"
        rm -f "$a"
        found=$((found + 1))
    done
    grep "^fuzz_$name: " "$log" | tail -1   # a target's own count (fuzz_lcm: packets accepted)
    printf 'fuzz_%s: %s s, %s executions (%s/s), cov: %s ft: %s corpus: %s, %d crash input(s), exit %s\n' \
        "$name" "$secs" "${execs:-?}" "${speed:-?}" "${cov:-?}" "${ft:-?}" "${corp:-?}" "$found" "$rc"
    if [ "$rc" -ne 0 ] || [ "$found" -ne 0 ]; then
        fail=1 nfail=$((nfail + 1))
        grep -E 'ERROR|SUMMARY|#[0-9]+ in ' "$log" | head -20
    else
        npass=$((npass + 1))
    fi
    if [ "${FUZZ_MERGE:-0}" = 1 ]; then
        "$bin" -set_cover_merge=1 -max_len=16384 "tests/fuzz/corpus/$name" "$work" >"$build/merge_$name.log" 2>&1
        echo "fuzz_$name: tests/fuzz/corpus/$name holds $(ls "tests/fuzz/corpus/$name" | wc -l) inputs"
    fi
done
echo "$npass passed, $nfail failed"
exit $fail
