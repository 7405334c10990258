"""test_jobs.py - --jobs N writes what --jobs 1 writes (TAP).

every streaming verb x format x robot, with bad records at the first line, in the middle
and at the block boundaries (jobs.c cuts 256 lines a block), --keep-going, csv headers,
--echo, the warnings said once a stream, soft failures (ik), scan's samples and seeds:
stdout, stderr and the exit status of --jobs 2 and 3 byte for byte those of --jobs 1.
the --jobs 1 run is the serial loop of main.c, untouched by jobs.c, so it is the reference."""
import json
import os
import random
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tap  # noqa: E402

D = os.environ.get("DHSOLVE", "./dhsolve")
ENV = dict(os.environ, DHSOLVE_ROBOTS="robots")
BLOCK = 256


def run(args, data=None, jobs=1):
    p = subprocess.run([D] + args + ["--jobs", str(jobs)], input=data, capture_output=True, env=ENV)
    return p.returncode, p.stdout, p.stderr


def same(args, data, desc, jobs=(2, 3)):
    """--jobs 1 against each of jobs; one check.  the reference must have output"""
    ref = run(args, data, 1)
    bad = []
    for j in jobs:
        got = run(args, data, j)
        if got != ref:
            which = "status" if got[0] != ref[0] else "stdout" if got[1] != ref[1] else "stderr"
            bad.append(f"--jobs {j}: {which} differs (status {got[0]} against {ref[0]}; "
                       f"{len(got[1])}/{len(ref[1])} stdout bytes, stderr {got[2][:300]!r} against {ref[2][:300]!r})")
    tap.check(not bad and (ref[1] or ref[2]), f"{desc}: --jobs {'/'.join(map(str, jobs))} = --jobs 1 "
              f"(status {ref[0]}, {len(ref[1])} bytes)", "\n".join(bad) or "no output at all")
    return ref


def nq(robot):
    return json.loads(run(["info", robot, "-f", "json"])[1])["n"]


def records(rng, n, count, groups, lo=-2.5, hi=2.5):
    return [" ".join("%.6f" % rng.uniform(lo, hi) for _ in range(n * groups)) for _ in range(count)]


def text(lines):
    return ("\n".join(lines) + "\n").encode()


rng = random.Random(16)
GROUPS = {"fk": 1, "jac": 1, "rank": 1, "dyn": 2, "id": 3, "fd": 3, "regress": 3}
N = 3 * BLOCK + 37          # four blocks, the last one short
FORMATS = ["plain", "csv", "json", "pretty"]

# ---- every streaming verb x format x robot ----
for robot in ["ur5", "panda", "planar2", "stanford"]:
    n = nq(robot)
    for verb, g in GROUPS.items():
        data = text(records(rng, n, N, g))
        for f in FORMATS:
            # every format on the UR5; plain and json on the others (the rest is format x verb)
            if robot != "ur5" and f in ("csv", "pretty"):
                continue
            same([verb, robot, "-f", f], data, f"{verb} {robot} -f {f}", jobs=(2,) if f != "plain" else (2, 3))

# options that change the records
n6 = text(records(rng, 6, N, 1))
same(["rank", "ur5", "--task", "x,y,z", "--frame", "tool"], n6, "rank --task --frame")
same(["dyn", "panda", "--christoffel", "-f", "json"], text(records(rng, 7, 300, 2)), "dyn --christoffel panda json")
same(["dyn", "ur5", "--christoffel", "-f", "csv"], text(records(rng, 6, 300, 2)), "dyn --christoffel ur5 csv")
same(["fk", "ur5", "--rot", "quat", "--links", "-f", "csv"], n6, "fk --rot quat --links csv")
same(["jac", "ur5", "--analytic", "rpy"], n6, "jac --analytic rpy")
same(["id", "ur5", "--method", "lagrange", "--rigid"], text(records(rng, 6, N, 3)), "id --method lagrange --rigid")
for f in FORMATS:
    same(["jac", "ur5", "--echo", "--deg", "-f", f], text(records(rng, 6, N, 1, -150, 150)), f"jac --echo --deg -f {f}", jobs=(2,))
same(["dyn", "ur5", "--echo", "-f", "csv"], text(records(rng, 6, N, 2)), "dyn --echo csv")

# ---- ik: targets from fk, some out of reach (a soft failure: output, message, exit 1) ----
qs = records(rng, 6, 600, 1)
poses = run(["fk", "ur5"], text(qs))[1].decode().splitlines()
for i in range(0, len(poses), 97):
    v = poses[i].split()
    v[3] = "5"          # x = 5 m: beyond the arm
    poses[i] = " ".join(v)
same(["ik", "ur5", "--restarts", "2", "--iterations", "60"], text(poses), "ik ur5, targets out of reach among them")
same(["ik", "ur5", "--all", "-f", "json"], text(poses[:400]), "ik --all ur5 json")
same(["ik", "ur5", "--all", "--keep-going"], text(poses[:400]), "ik --all --keep-going")
qp = records(rng, 7, 300, 1, -1.5, 1.5)
tips = [" ".join(l.split()[k] for k in (3, 7, 11)) for l in run(["fk", "panda"], text(qp))[1].decode().splitlines()]
same(["ik", "panda", "--pose", "position", "--restarts", "3"], text(tips), "ik panda --pose position")

# ---- bad records: the first, the middle, the block boundaries; with and without --keep-going ----
for at in [0, 1, 100, BLOCK - 1, BLOCK, BLOCK + 1, 2 * BLOCK, N - 1]:
    lines = records(rng, 6, N, 1)
    lines[at] = "1 2 oops 4 5 6"
    for kg in ([], ["--keep-going"]):
        for f in (["plain"], ["csv"]) if at in (0, BLOCK) else (["plain"],):
            same(["fk", "ur5", "-f", f[0]] + kg, text(lines),
                 f"a bad record at line {at + 1}{' --keep-going' if kg else ''} -f {f[0]}", jobs=(2, 3))
# many bad records of every kind: wrong count, bad token, outside the limits (error), long line
lines = records(rng, 6, N, 1)
for i in range(3, N, 41):
    lines[i] = "1 2 3"
for i in range(7, N, 53):
    lines[i] = "1 2 3 4 5 x"
for i in range(11, N, 67):
    lines[i] = "1 2 3 4 5 7.5"       # q6 beyond 2 pi: the limits, and degrees once
lines[300] = "1 " * (1 << 20)
same(["rank", "ur5", "--keep-going"], text(lines), "bad records of every kind --keep-going, a long line")
same(["rank", "ur5", "--keep-going", "--limits", "error"], text(lines), "--limits error --keep-going")
same(["rank", "ur5"], text(lines), "bad records without --keep-going: the first stops")
same(["rank", "ur5", "--limits", "ignore", "--keep-going", "-f", "json"], text(lines), "--limits ignore --keep-going json")

# the warnings said once a stream, first in a later block (each worker's block says its own)
lines = records(rng, 6, N, 1)
for i in list(range(BLOCK + 5, N, 31)):
    lines[i] = "90 0 0 0 0 0"        # looks like degrees (once)
lines[2 * BLOCK + 3] = "pi/2 0 0 0 0 0"  # an expression under --deg warns once
lines[3 * BLOCK + 3] = "0 pi/4 0 0 0 0"
same(["fk", "ur5"], text(lines), "'looks like degrees' once, from the second block on")
same(["fk", "ur5", "--deg", "--keep-going"], text(lines), "the parser's pi-under---deg warning once")

# csv headers, blank and comment lines, named configurations, a header that is a record
hdr = ["q1,q2,q3,q4,q5,q6", "", "# a comment"] + records(rng, 6, N, 1)
hdr[BLOCK] = ""
hdr[BLOCK + 1] = "qz"
same(["fk", "ur5", "-f", "csv"], text(hdr), "a csv header line, blanks, comments, a configuration")
same(["jac", "ur5", "-f", "csv", "--echo"], text(["", "q1 q2 q3 q4 q5 q6"] + records(rng, 6, N, 1)), "header after a blank, --echo csv")
same(["fk", "ur5"], text(["h9 1 2 3 4 5"] + records(rng, 6, 10, 1)), "a mistyped first record is an error, not a header")
same(["fk", "ur5", "--unbuffered"], n6, "--unbuffered")
got = run(["fk", "ur5"], b"", 2)
tap.equal(got, (0, b"", b""), "no input: nothing, status 0")
got, ref = run(["fk", "ur5"], n6, 0), run(["fk", "ur5"], n6, 1)
tap.check(got == ref, "--jobs 0 (every core) = --jobs 1")

# a read error (stdin a directory): the message and status 2, as with one thread
fd = os.open(".", os.O_RDONLY)
res = [subprocess.run([D, "fk", "ur5", "--jobs", str(j)], stdin=fd, capture_output=True, env=ENV) for j in (1, 2)]
os.close(fd)
tap.check(res[0].returncode == 2 and b"read error" in res[0].stderr and
          [(r.returncode, r.stdout, r.stderr) for r in res[1:]] == [(res[0].returncode, res[0].stdout, res[0].stderr)],
          "a read error: --jobs 2 = --jobs 1 (status 2, '<stdin>: read error')", repr([r.stderr for r in res]))

# ---- scan: its random sequence split exactly ----
for args in (["--samples", "3000"], ["--samples", "2500", "--seed", "99"], ["--grid", "5"],
             ["--samples", "3000", "--singular-only", "--tol", "0.05"], ["qz", "--range", "q2=-1:1", "--range", "q3=0:3", "--samples", "777"]):
    for f in (["plain"], ["csv"], ["json"]) if args[1] == "3000" and len(args) == 2 else (["plain"],):
        same(["scan", "ur5", "-f", f[0]] + args, None, f"scan {' '.join(args)} -f {f[0]}", jobs=(2, 3))
same(["scan", "panda", "--samples", "1500", "--seed", "5", "-f", "json"], None, "scan panda json")
same(["scan", "planar2", "--samples", "1000", "--singular-only", "--tol", "0.1"], None, "scan planar2 --singular-only")
same(["scan", "ur5", "--samples", "3"], None, "scan of fewer samples than a block")

# ---- what refuses --jobs: verbs that carry state from record to record ----
for args, word in ((["observe", "ur5"], "observe carries its estimate"), (["ik", "ur5", "--track"], "--track"),
                   (["sim", "ur5"], "in sequence"), (["traj", "ur5", "qz", "qz"], "in sequence"),
                   (["fk", "ur5", "--lcm"], "--lcm")):
    st, out, err = run(args, b"", 2)
    tap.check(st == 2 and word.encode() in err and not out, f"{args[0]} {' '.join(args[2:])} --jobs 2: a usage error naming why",
              f"status {st}: {err!r}")
st, out, err = run(["observe", "ur5"], b"", 1)
tap.check(b"--jobs" not in err, "--jobs 1 is the default and refused by none", err)
st, out, err = run(["fk", "ur5", "qz", "--jobs", "x"])
tap.check(st == 2 and b"--jobs needs a whole number" in err, "--jobs x: a usage error", err)

# ---- a stop: whole records, 128 + the signal ----
for sig in (signal.SIGINT, signal.SIGTERM):
    p = subprocess.Popen([D, "rank", "ur5", "--jobs", "2"], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, env=ENV)
    p.stdin.write(text(records(rng, 6, 200, 1)))  # its output fits in the pipe
    p.stdin.flush()
    time.sleep(0.5)             # the input open: dhsolve waits for more
    p.send_signal(sig)
    out, err = p.communicate(timeout=20)
    lines = out.decode().split("\n")
    ok = p.returncode == 128 + sig and out.endswith(b"\n") and len(lines) > 1 and \
        all(len(l.split()) == 11 for l in lines[:-1])
    tap.check(ok, f"{signal.Signals(sig).name} with --jobs 2: {len(lines) - 1} whole records, status {p.returncode}",
              f"status {p.returncode}, stderr {err!r}, last {lines[-2:]!r}")

sys.exit(tap.done())
