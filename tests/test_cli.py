"""The command line: help, version, formats, stdout/stderr discipline, options (install: test_install.sh).

Values asserted here come from the definitions (T of a rotation about z, the straight
planar arm), from the other output formats of the same run, or from the exit-status table
of dhsolve(1)."""
import json
import math
import os
import subprocess
import sys
import tempfile

import tap
from tap import check

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.abspath(os.environ.get("DHSOLVE", os.path.join(ROOT, "dhsolve")))


def run(args, stdin=None, env=None):
    return subprocess.run([BIN] + args, input=stdin, cwd=ROOT, env=env,
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


r = run(["--help"])
check(r.returncode == 0 and r.stdout.startswith("usage: dhsolve") and r.stderr == "",
      "--help: usage on stdout, exit 0")
for verb in ["info", "fk", "jac", "rank"]:
    check(f"  {verb} " in r.stdout, f"--help lists {verb}")
r = run(["--version"])
check(r.returncode == 0 and r.stdout.startswith("dhsolve "), "--version")
r = run([])
check(r.returncode == 2 and r.stdout == "" and "missing VERB" in r.stderr and "--help" in r.stderr,
      "no arguments: usage error, exit 2, hint")
r = run(["fly", "robots/ur5.dh"])
check(r.returncode == 2 and "unknown verb 'fly'" in r.stderr, "unknown verb: exit 2")
r = run(["fk", "robots/ur5.dh", "--bogus"])
check(r.returncode == 2 and "unknown option '--bogus'" in r.stderr, "unknown option: exit 2")
r = run(["fk", "robots/ur5.dh", "--all", "--frame", "tool"])
check(r.returncode == 2 and "--frame applies to jac and rank only" in r.stderr, "option that does not apply: exit 2")
r = run(["fk", "robots/ur5.dh", "--format"])
check(r.returncode == 2 and "needs a value" in r.stderr, "option without its value: exit 2")
r = run(["fk", "robots/no-such.dh", "0"])
check(r.returncode == 2 and r.stdout == "" and "No such file" in r.stderr, "missing robot file: exit 2")

# planar2, straight along x: T = translation (1.8, 0, 0)
want = [1, 0, 0, 1.8, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
r = run(["fk", "robots/planar2.dh", "0", "0"])
check(r.returncode == 0 and [float(x) for x in r.stdout.split()] == want, "fk plain: straight planar arm")

# one stream, four formats, the same numbers
qs = "0.1 0.2 0.3 0.4 0.5 0.6\n-1 0.5 2 -0.3 1.1 3\n0,0,0,0,0,0\n"
plain = run(["fk", "robots/ur5.dh", "--format", "plain"], qs).stdout.splitlines()
csv = run(["fk", "robots/ur5.dh", "--format", "csv"], qs).stdout.splitlines()
js = run(["fk", "robots/ur5.dh", "--format", "json"], qs).stdout.splitlines()
check(len(plain) == 3 and len(csv) == 4 and len(js) == 3, "one output record per input record (csv: one header)")
check(csv[0] == ",".join(f"T{i}{j}" for i in range(1, 5) for j in range(1, 5)), "csv header T11..T44")
same = True
for p, c, j in zip(plain, csv[1:], js):
    pv = [float(x) for x in p.split()]
    cv = [float(x) for x in c.split(",")]
    jv = [x for row in json.loads(j)["T"] for x in row]
    same = same and pv == cv == jv
check(same, "plain, csv and json carry identical numbers")
check(all(repr(float(x)) == x or float(x) == int(float(x)) for x in plain[1].split()),
      "numbers are the shortest round-trip form")

# the rotation about z of a one-joint arm at q: [[c,-s],[s,c]] exactly as cos/sin give them
with tempfile.NamedTemporaryFile("w", suffix=".dh", delete=False) as f:
    f.write("robot rz\nconvention standard\nlink 0 0 0 q1\nconfig quarter 0.7\n")
    rz = f.name
r = run(["fk", rz, "0.7"])
v = [float(x) for x in r.stdout.split()]
check(v[0] == math.cos(0.7) and v[1] == -math.sin(0.7) and v[4] == math.sin(0.7), "fk: bit-exact cos/sin of a z rotation")
check(run(["fk", rz, "quarter"]).stdout == r.stdout, "a configuration name stands for its values")
check(run(["fk", rz, "--deg", str(math.degrees(0.7))]).stdout.split()[0] == r.stdout.split()[0], "--deg")
os.unlink(rz)

# --all: 16 numbers per link frame, then the tool
r = run(["fk", "robots/fivebar.dh", "0.4", "1.2", "--all", "--format", "json"])
o = json.loads(r.stdout)
check(len(o["frames"]) == 4 and len(o["T"]) == 4, "fk --all json: every frame of both chains and the tool")
r = run(["fk", "robots/fivebar.dh", "0.4", "1.2", "--all"])
check(len(r.stdout.split()) == 16 * 5, "fk --all plain: 16 per frame")

# jac and rank
r = run(["jac", "robots/planar2.dh", "0", "0", "--format", "json"])
J = json.loads(r.stdout)["J"]
check(J == [[0, 0], [1.8, 0.8], [0, 0], [0, 0], [0, 0], [1, 1]], "jac: straight planar arm", J)
r = run(["rank", "robots/planar2.dh", "0.5", "0", "--format", "json"])
o = json.loads(r.stdout)
check(o["rank"] == 1 and o["full"] == 2 and o["singular"] is True and o["task"] == "x y", "rank planar2 straight: 1 of 2 on x y")
check(abs(abs(o["lost"][0][0]) - math.cos(0.5)) < 1e-12 and abs(abs(o["lost"][0][1]) - math.sin(0.5)) < 1e-12,
      "rank: the lost direction of the straight arm is along the arm", o["lost"])
r = run(["rank", "robots/planar2.dh", "0.5", "0", "--task", "x,y,z,rx,ry,rz", "--format", "json"])
o = json.loads(r.stdout)
check(o["rank"] == 2 and o["full"] == 2 and not o["singular"], "rank --task all six rows: the planar arm can still turn")
r = run(["rank", "robots/ur5.dh", "0.3", "-1.2", "1", "0.4", "0", "0.7"])
f = r.stdout.split()
check(f[:3] == ["5", "6", "1"], "rank plain: rank full singular first", r.stdout)
r = run(["rank", "robots/ur5.dh", "0.3", "-1.2", "1", "0.4", "0.2", "0.7", "--format", "json"])
check(json.loads(r.stdout)["rank"] == 6, "UR5 regular configuration: rank 6")

# the class of a six-joint arm's singularity: det J = a2 a3 s3 s5 (a2 c2 + a3 c23 + d5 s234)
for q, want in [("0.3 -1.2 1 0.4 0 0.7", "wrist"), ("0.3 -1.2 0 0.4 0.5 0.7", "elbow"),
                ("0.3 -1.2 1 0.4 0.5 0.7", "none")]:
    o = json.loads(run(["rank", "robots/ur5.dh", *q.split(), "--format", "json"]).stdout)
    check(o["singularity"] == want, f"rank names the UR5's singularity at q = ({q}): {want}", o["singularity"])
# shoulder: solve a2 c2 + a3 c23 + d5 s234 = 0 for q2 at q3 = 1, q4 = 0.4
a2, a3, d5 = -0.425, -0.39225, 0.09465
f = lambda q2: a2 * math.cos(q2) + a3 * math.cos(q2 + 1) + d5 * math.sin(q2 + 1.4)
lo, hi = 0.0, 3.0
for _ in range(200):
    mid = (lo + hi) / 2
    lo, hi = (lo, mid) if f(lo) * f(mid) <= 0 else (mid, hi)
o = json.loads(run(["rank", "robots/ur5.dh", "0.3", repr(lo), "1", "0.4", "0.5", "0.7", "--format", "json", "--tol", "1e-8"]).stdout)
check(o["rank"] == 5 and o["singularity"] == "shoulder", "rank names the UR5's shoulder singularity", o)

# id: the Lagrangian path (D qdd + C qd + g from numeric derivatives) agrees with newton-euler
rec = "0.1 0.2 0.3 0.4 0.5 0.6 1 -2 0.5 3 -1 2 0.3 0.2 -0.1 1 2 -3\n-1 0.5 2 -0.3 1.1 3 0 0 0 0 0 0 0 0 0 0 0 0\n"
for robot in ["ur5", "puma560", "arm6"]:
    ne = [[float(x) for x in l.split()] for l in run(["id", f"robots/{robot}.dh"], rec).stdout.splitlines()]
    la = [[float(x) for x in l.split()] for l in run(["id", f"robots/{robot}.dh", "--method", "lagrange"], rec).stdout.splitlines()]
    err = max(abs(a - b) / max(1, max(abs(x) for x in r1)) for r1, r2 in zip(ne, la) for a, b in zip(r1, r2))
    check(len(ne) == len(la) == 2 and err < 1e-9, f"id {robot}: --method lagrange = newton-euler (1e-9 rel, got {err:.1e})")

# --keep-going: the bad line is reported, the good ones all come out
r = run(["fk", "robots/planar2.dh", "--keep-going"], "0 0\nx\n0 0\n")
check(r.returncode == 1 and len(r.stdout.splitlines()) == 2 and "<stdin>:2:" in r.stderr, "--keep-going")

# a run verb's bad record names its line as the stream does, after the records before it
r = run(["sim", "robots/planar2.dh", "--torque", "-", "--steps", "5"], "0 0 0 0\n1 2\nx\n")
check(r.returncode == 1 and r.stderr == "<stdin>:3: not a number or a configuration of planar2: 'x'\n"
      and len(r.stdout.splitlines()) == 2, "sim: a bad torque record is <stdin>:LINE, exit 1", r.stderr)

# command-line values are never cut, whatever their length (fk, sim and scan share the join)
z = "0." + "0" * 5000
for args in (["fk", "robots/planar2.dh"], ["sim", "robots/planar2.dh", "--steps", "2"],
             ["scan", "robots/planar2.dh", "--range", "q1=0:1", "--grid", "2"]):
    nv = 4 if args[0] == "sim" else 2
    long = run(args + [z] + ["0.5"] * (nv - 1))
    short = run(args + ["0"] + ["0.5"] * (nv - 1))
    check(long.returncode == 0 and long.stdout == short.stdout and long.stdout != "",
          f"{args[0]}: a 5000-character value on the command line reads whole", long.stderr)

# output errors
r = subprocess.run(f"{BIN} fk robots/ur5.dh qz > /dev/full", shell=True, cwd=ROOT,
                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
check(r.returncode == 2 and "write error" in r.stderr, "write to a full disk: exit 2")
r = subprocess.run(f"yes 0.1 0.2 0.3 0.4 0.5 0.6 | head -200000 | {BIN} fk robots/ur5.dh | head -1",
                   shell=True, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
check(len(r.stdout.splitlines()) == 1 and r.stderr == "", "a reader that leaves early ends dhsolve quietly")
sys.exit(tap.done())
