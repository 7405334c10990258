"""ik --all and ik --track from the command line (TAP).

fk | ik --all in a pipe on the shipped six-joint arms: the configuration that made each
pose is among the solutions (1e-9 modulo a turn), every solution gives the pose back
(every entry of T within 1e-10) by an independent standard-DH forward kinematics written
here from the tables (UR5, Puma 560), and by dhsolve fk for the others; the plain and
json layouts of the contract; a modified-DH arm with a base and a tool; labels against
`dhsolve rank`'s singularity class; limits,
--wrap, --deg; --track along a circle through the UR5's workspace never jumps, and a
jump or an unreachable record is reported; bad uses are errors."""
import json
import math
import os
import random
import subprocess
import sys
import tempfile

import tap
from tap import check

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.abspath(os.environ.get("DHSOLVE", os.path.join(ROOT, "dhsolve")))


def run(args, stdin=None):
    return subprocess.run([BIN] + args, input=stdin, cwd=ROOT,
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)




# ---- an independent forward kinematics: standard DH, Rz(theta) Tz(d) Tx(a) Rx(alpha) ----
UR5 = [(0.089159, 0, 90), (0, -0.425, 0), (0, -0.39225, 0), (0.10915, 0, 90), (0.09465, 0, -90), (0.0823, 0, 0)]
PUMA = [(0.67183, 0, 90), (0, 0.4318, 0), (0.15005, 0.0203, -90), (0.4318, 0, 90), (0, 0, -90), (0, 0, 0)]


def matmul(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def fk_dh(table, q):
    T = [[1.0 if i == j else 0.0 for j in range(4)] for i in range(4)]
    for (d, a, al), th in zip(table, q):
        al = math.radians(al)
        ct, st, ca, sa = math.cos(th), math.sin(th), math.cos(al), math.sin(al)
        T = matmul(T, [[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]])
    return [x for row in T for x in row]


def turn_dist(a, b):
    return max(abs(math.remainder(x - y, 2 * math.pi)) for x, y in zip(a, b))


def parse_plain(line, nq=6):
    v = [float(x) for x in line.split()]
    k = int(v[0])
    return k, [v[1 + i * nq:1 + (i + 1) * nq] for i in range(k)], len(v) == 1 + k * nq


# ---- fk | ik --all on the shipped arms ----
for robot, table in [("ur5", UR5), ("ur10", None), ("ur5-seed", None), ("puma560", PUMA), ("arm6", None)]:
    path = f"robots/{robot}.dh"
    qs = run(["scan", path, "--samples", "200", "--seed", "3", "--format", "plain"]).stdout.splitlines()
    qs = [[float(x) for x in l.split()[:6]] for l in qs]
    text = "".join(" ".join(repr(x) for x in q) + "\n" for q in qs)
    fk = subprocess.run(f"'{BIN}' fk {path} | '{BIN}' ik {path} --all", shell=True, cwd=ROOT, input=text,
                        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lines = fk.stdout.splitlines()
    T = [[float(x) for x in l.split()] for l in run(["fk", path], text).stdout.splitlines()]
    found = layout = 0
    sols, owner = [], []
    for i, l in enumerate(lines):
        k, s, good = parse_plain(l)
        layout += good
        found += any(turn_dist(x, qs[i]) < 1e-9 for x in s)
        sols += s
        owner += [i] * k
    check(fk.returncode == 0 and len(lines) == len(qs) == 200 and layout == 200,
          f"{robot}: fk | ik --all, 200 records, plain layout k then k*6 numbers", fk.stderr[:300])
    check(found == 200, f"{robot}: the configuration of every pose is among the solutions ({found}/200)")
    # every solution back to its pose
    if table:
        back = [fk_dh(table, s) for s in sols]
        how = "an independent DH forward kinematics"
    else:
        back = [[float(x) for x in l.split()] for l in
                run(["fk", path, "--limits", "ignore"], "".join(" ".join(repr(x) for x in s) + "\n" for s in sols)).stdout.splitlines()]
        how = "dhsolve fk"
    worst = max(max(abs(a - b) for a, b in zip(back[j], T[owner[j]])) for j in range(len(sols)))
    counts = [parse_plain(l)[0] for l in lines]
    print(f"# {robot}: {len(sols)} solutions for 200 poses (counts {sorted(set(counts))}, 8 at {counts.count(8)}), "
          f"worst |dT| {worst:.2g} by {how}")
    check(worst <= 1e-10, f"{robot}: every solution gives its pose back within 1e-10 ({how})", f"worst {worst}")

# limits: the Puma's solutions inside its limits (fk --limits error stops at the first outside)
qs = run(["scan", "robots/puma560.dh", "--samples", "100", "--seed", "4", "--format", "plain"]).stdout
qs = "".join(" ".join(l.split()[:6]) + "\n" for l in qs.splitlines())
out = subprocess.run(f"'{BIN}' fk robots/puma560.dh | '{BIN}' ik robots/puma560.dh --all", shell=True, cwd=ROOT,
                     input=qs, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True).stdout.splitlines()
sols = [s for l in out for s in parse_plain(l)[1]]
r = run(["fk", "robots/puma560.dh", "--limits", "error"], "".join(" ".join(repr(x) for x in s) + "\n" for s in sols))
check(len(out) == 100 and r.returncode == 0 and len(sols) > 100, f"puma560: {len(sols)} solutions of 100 poses, all inside the limits",
      r.stderr[:200])
ignored = subprocess.run(f"'{BIN}' fk robots/puma560.dh | '{BIN}' ik robots/puma560.dh --all --limits ignore", shell=True,
                         cwd=ROOT, input=qs, stdout=subprocess.PIPE, text=True).stdout.splitlines()
nign = sum(parse_plain(l)[0] for l in ignored)
check(nign > len(sols), f"puma560: --limits ignore keeps the {nign - len(sols)} outside as well")

# ---- json layout and labels against rank ----
pose = run(["fk", "robots/ur5.dh", "0.3", "-1", "1.2", "0.4", "0.8", "-0.5"]).stdout
r = run(["ik", "robots/ur5.dh", "--all", "--format", "json"], pose)
j = json.loads(r.stdout)
check(list(j)[:4] == ["count", "solutions", "branch", "structure"] and j["count"] == 8 and len(j["solutions"]) == 8
      and j["structure"] == "ur" and len(set(j["branch"])) == 8, "ur5 json: count, solutions, branch, structure; 8 distinct labels",
      r.stdout[:300])
words = [set(b.split(", ")) for b in j["branch"]]
pairs = [("shoulder left", "shoulder right"), ("elbow up", "elbow down"), ("wrist no flip", "wrist flip")]
check(all(sum(p[0] in w for w in words) == 4 and sum(p[1] in w for w in words) == 4 for p in pairs),
      "ur5: each family's two labels on four solutions each")
pj = run(["ik", "robots/puma560.dh", "--all", "--format", "json", "--limits", "ignore"],
         run(["fk", "robots/puma560.dh", "0.3", "0.5", "-0.5", "0.4", "0.8", "-0.5"]).stdout).stdout
check(json.loads(pj)["structure"] == "spherical-wrist" and json.loads(pj)["count"] == 8, "puma560 json: spherical-wrist, 8")

# at singular poses the label and dhsolve rank agree on the family
agree = total = 0
for q, fam in [("0.3 -1 1.2 0.4 0 -0.5", "wrist"), ("0.3 -1 0 0.4 0.8 -0.5", "elbow"), ("0.3 -1 1.2 0.4 0.8 -0.5", None)]:
    p = run(["fk", "robots/ur5.dh"] + q.split()).stdout
    j = json.loads(run(["ik", "robots/ur5.dh", "--all", "--format", "json"], p + "").stdout)
    for s, b, cls in zip(j["solutions"], j["branch"], j["singularity"]):
        rk = json.loads(run(["rank", "robots/ur5.dh", "--format", "json"] + [repr(x) for x in s]).stdout)
        total += 1
        said = set(rk["singularity"].split("+")) - {"none"}
        mine = {f for f in ("shoulder", "elbow", "wrist") if f + " singular" in b}
        agree += said == mine == (set(cls.split("+")) - {"none"})
check(total >= 10 and agree == total, f"ur5: singular labels match dhsolve rank's class at {agree}/{total} solutions")

# --deg: the same solutions in degrees
d = parse_plain(run(["ik", "robots/ur5.dh", "--all", "--deg"], pose).stdout)[1]
rr = parse_plain(run(["ik", "robots/ur5.dh", "--all"], pose).stdout)[1]
check(len(d) == 8 and max(abs(a - math.degrees(b)) for x, y in zip(d, rr) for a, b in zip(x, y)) < 1e-9, "--deg: solutions in degrees")

# --wrap: the UR5's +-360 deg limits hold 2 turns of each joint: 8 x 64 solutions
k, w, good = parse_plain(run(["ik", "robots/ur5.dh", "--all", "--wrap"], pose).stdout)
inside = all(-2 * math.pi - 1e-12 <= x <= 2 * math.pi + 1e-12 for s in w for x in s)
distinct = len({tuple(round(x, 6) for x in s) for s in w})
check(k == 512 and good and inside and distinct == 512 and all(any(turn_dist(s, x) < 1e-12 for x in rr) for s in w),
      f"--wrap: {k} solutions (8 x 2^6), distinct, inside the limits, each a turn of one of the 8")

# near-singular and singular poses: no NaN, every solution back
bad = 0
for q5 in [0, 1e-12, 1e-9, 1e-7, 1e-5]:
    for q3 in [0, 1e-10, 1e-6, 1.2]:
        p = run(["fk", "robots/ur5.dh", "0.3", "-1", str(q3), "0.4", str(q5), "-0.5"]).stdout
        r = run(["ik", "robots/ur5.dh", "--all"], p)
        k, s, good = parse_plain(r.stdout)
        T = [float(x) for x in p.split()]
        ok = r.returncode == 0 and good and k >= 1 and "nan" not in r.stdout
        ok = ok and all(max(abs(a - b) for a, b in zip(fk_dh(UR5, x), T)) <= 1e-10 for x in s)
        bad += not ok
check(bad == 0, f"ur5 near q5 = 0 and q3 = 0: at least one solution, no NaN, each back within 1e-10 ({bad} bad of 20)")

# out of reach: count 0, the stream goes on, exit 1, the record named
far = "1 0 0 5 0 1 0 0 0 0 1 0 0 0 0 1\n"
r = run(["ik", "robots/ur5.dh", "--all"], far + pose)
check(r.returncode == 1 and r.stdout.splitlines()[0] == "0" and r.stdout.splitlines()[1].startswith("8 ")
      and "<stdin>:1: no solution: the pose is out of reach" in r.stderr, "out of reach: 0, the stream goes on, exit 1", r.stderr)

# ---- --track: a circle through the UR5's workspace, the tool pointing down ----
def circle(steps, r=0.2, z=0.3):
    s = ""
    for i in range(steps + 1):
        t = 2 * math.pi * i / steps
        x, y = 0.35 + r * math.cos(t), -0.1 + r * math.sin(t)
        s += f"1 0 0 {x!r} 0 -1 0 {y!r} 0 0 -1 {z!r} 0 0 0 1\n"
    return s


poses = circle(720)
r = run(["ik", "robots/ur5.dh", "--track", "--from", "home"], poses)
qs = [[float(x) for x in l.split()[:6]] for l in r.stdout.splitlines()]
oks = [l.split()[6] for l in r.stdout.splitlines()]
step = max(max(abs(a - b) for a, b in zip(qs[i], qs[i - 1])) for i in range(1, len(qs)))
T = [[float(x) for x in l.split()] for l in poses.splitlines()]
worst = max(max(abs(a - b) for a, b in zip(fk_dh(UR5, q), t)) for q, t in zip(qs, T))
print(f"# ur5 --track along a circle of 721 poses: largest step {step:.3g} rad, worst |dT| {worst:.2g}")
check(r.returncode == 0 and r.stderr == "" and len(qs) == 721 and set(oks) == {"1"} and step < 0.05 and worst <= 1e-10,
      "ur5 --track: a circle never jumps (steps < 0.05 rad), every answer reached and back within 1e-10", r.stderr[:300])
# the answers of one branch: stays on it, and equals the branch nearest a seed started near it
r0 = run(["ik", "robots/ur5.dh", "--all", "--format", "json"], poses.splitlines()[0] + "\n")
branches = json.loads(r0.stdout)["solutions"]
near = min(branches, key=lambda b: turn_dist(b, qs[0]))
check(turn_dist(near, qs[0]) < 1e-9, "--track: its first answer is one of --all's solutions")
seeded = run(["ik", "robots/ur5.dh", "--track"], poses.splitlines()[0] + " " + " ".join(repr(x) for x in qs[0]) + "\n")
check(max(abs(a - b) for a, b in zip([float(x) for x in seeded.stdout.split()[:6]], qs[0])) < 1e-9,
      "--track: a record's seed starts the track there")
# coarse steps beyond a small --jump are reported, the stream goes on
r = run(["ik", "robots/ur5.dh", "--track", "--jump", "0.01", "--from", "home"], circle(36))
check(r.returncode == 1 and len(r.stdout.splitlines()) == 37 and "<stdin>:2: jump of" in r.stderr,
      "--track --jump 0.01 on a coarse circle: jumps reported per record, exit 1", r.stderr[:200])
# out of reach in the middle: the previous answer, ok 0, reported, then the track goes on
pl = poses.splitlines()
r = run(["ik", "robots/ur5.dh", "--track", "--from", "home"], "\n".join(pl[:3] + [far.strip()] + pl[3:6]) + "\n")
lines = r.stdout.splitlines()
check(r.returncode == 1 and lines[3].split()[:6] == lines[2].split()[:6] and lines[3].split()[6] == "0"
      and lines[4].split()[6] == "1" and "<stdin>:4: no solution: the pose is out of reach" in r.stderr,
      "--track: an unreachable record repeats the previous answer with ok 0, reported; the track goes on", r.stderr)

# a modified-DH arm with a shoulder offset, a spherical wrist, a base and a tool: ortho-parallel
MOD = """format 1
robot modarm
convention modified
angles deg
base tx 0.1 rz 20
link 0.4   0     0    q1
link 0.05  0.1   90   q2 + 10
link 0.02  0.5   0    q3
link 0.45  0.05  90   q4
link 0     0    -90   q5
link 0     0     90   q6
tool t tz 0.1 rx 30
"""
with tempfile.TemporaryDirectory() as d:
    path = os.path.join(d, "modarm.dh")
    with open(path, "w") as f:
        f.write(MOD)
    rnd = random.Random(14)
    qs = [[rnd.uniform(-math.pi, math.pi) for _ in range(6)] for _ in range(50)]
    text = "".join(" ".join(repr(x) for x in q) + "\n" for q in qs)
    T = [[float(x) for x in l.split()] for l in run(["fk", path], text).stdout.splitlines()]
    r = run(["ik", path, "--all", "--format", "json"], "".join(" ".join(repr(x) for x in t) + "\n" for t in T))
    js = [json.loads(l) for l in r.stdout.splitlines()]
    found = sum(any(turn_dist(s, q) < 1e-9 for s in j["solutions"]) for j, q in zip(js, qs))
    sols = [(s, i) for i, j in enumerate(js) for s in j["solutions"]]
    back = [[float(x) for x in l.split()] for l in
            run(["fk", path], "".join(" ".join(repr(x) for x in s) + "\n" for s, _ in sols)).stdout.splitlines()]
    worst = max(max(abs(a - b) for a, b in zip(back[k], T[i])) for k, (_, i) in enumerate(sols))
    check(len(js) == 50 and all(j["structure"] == "ortho-parallel" for j in js) and found == 50 and worst <= 1e-10,
          f"modified-DH arm with base and tool: ortho-parallel, configuration found {found}/50, "
          f"{len(sols)} solutions back within {worst:.2g}", r.stderr[:200])

# ---- structures refused, and bad uses ----
for robot, says in [("panda", "redundant"), ("planar2", "six joints")]:
    r = run(["ik", f"robots/{robot}.dh", "--all"], "")
    check(r.returncode == 2 and says in r.stderr and r.stdout == "", f"{robot}: ik --all refused: {says}", r.stderr)
r = run(["ik", "robots/stanford.dh", "--all", "--format", "json"],
        run(["fk", "robots/stanford.dh", "0.3", "-0.5", "0.6", "0.4", "0.8", "-0.5"]).stdout)
js = json.loads(r.stdout)
check(js["structure"] == "spherical-wrist" and js["count"] >= 2 and any(turn_dist(s, [0.3, -0.5, 0.6, 0.4, 0.8, -0.5]) < 1e-9 for s in js["solutions"]),
      f"stanford (prismatic q3): spherical-wrist, {js['count']} solutions inside the limits, its configuration among them")
for args, says in [(["--all", "--track"], "not both"), (["--wrap"], "--wrap applies"), (["--jump", "1"], "apply to ik --track"),
                   (["--all", "--format", "csv"], "plain or json"), (["--all", "--pose", "position"], "whole pose"),
                   (["--track", "--from", "nope"], "no configuration 'nope'"), (["--all", "--task", "x,y,z"], "six task rows")]:
    r = run(["ik", "robots/ur5.dh"] + args, "")
    check(r.returncode == 2 and says in r.stderr, f"ik {' '.join(args)}: usage error", r.stderr)
r = run(["fk", "robots/ur5.dh", "--track"], "")
check(r.returncode == 2 and "--track applies to ik only" in r.stderr, "fk --track: does not apply", r.stderr)
sys.exit(tap.done())
