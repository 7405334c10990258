# tap.sh - TAP lines for the shell tests (sourced): ok DESC, not_ok DESC [DETAIL...],
# check GOT WANT DESC, holds DESC CONDITION (a shell condition, eval'd), skip DESC WHY.
# n counts the tests, failed the failures.
n=0
failed=0
ok() { n=$((n + 1)); printf 'ok %d - %s\n' "$n" "$1"; }
not_ok() { n=$((n + 1)); failed=$((failed + 1)); printf 'not ok %d - %s\n' "$n" "$1"; shift; for l in "$@"; do printf '#   %s\n' "$l"; done; }
check() { if [ "$1" = "$2" ]; then ok "$3"; else not_ok "$3" "want: $2" "got:  $1"; fi; }
holds() { if eval "$2"; then ok "$1"; else not_ok "$1" "false: $2"; fi; }
skip() { n=$((n + 1)); printf 'ok %d - %s # SKIP %s\n' "$n" "$1" "$2"; }
