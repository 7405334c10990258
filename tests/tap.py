"""TAP lines for the Python tests, as tests/tap.sh does for the shell ones.

    import tap                       # tests/ is the script's directory, so on sys.path
    tap.check(cond, "what holds", detail)   # "ok N - ..." or "not ok N - ..." + "#   detail"
    tap.equal(got, want, "what")     # check(got == want) with want and got as the detail
    tap.skip("what", "why")          # "ok N - what # SKIP why": counted as neither
    sys.exit(tap.done())             # the plan "1..N"; 1 when a check failed

tests/run.sh counts the "ok" and "not ok" lines."""
import sys

n = 0
failed = 0


def check(cond, desc, detail=""):
    global n, failed
    n += 1
    print(("ok" if cond else "not ok") + f" {n} - {desc}")
    if not cond:
        failed += 1
        for line in str(detail or "").splitlines():
            print("#   " + line)
    sys.stdout.flush()
    return cond


def equal(got, want, desc):
    return check(got == want, desc, f"want: {want}\ngot:  {got}")


def skip(desc, why):
    global n
    n += 1
    print(f"ok {n} - {desc} # SKIP {why}")


def done():
    print(f"1..{n}")
    return 1 if failed else 0
