"""calib: synthetic arms (UR5, Puma 560, Panda, arm6 perturbed by up to 2 mm and 0.2 deg,
the UR5's parallel axes 2-3-4 as hayati links with beta) measured with fk of the perturbed
file: noiseless data recover them, noise gives the stated holdout rms, a joint never moved
leaves exactly the parameters it hides unidentifiable, and plain DH runs away."""
import json
import math
import os
import resource
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import tap  # noqa: E402

DH = os.environ.get("DHSOLVE", "./dhsolve")
TMP = tempfile.mkdtemp(prefix="dh_calib_")
rng = np.random.default_rng(2026)


def perturb(text, hay, ea=2e-3, eang=0.2):
    """the robot file with every link's constants moved by up to ea (m) and eang (deg);
    link lines hay (0-based) become hayati links with a beta up to eang"""
    out, k = [], 0
    for line in text.splitlines():
        w = line.split()
        if w and w[0] == "link":
            d, a, al, th = w[1:5]
            da, dd = (float(x) for x in rng.uniform(-ea, ea, 2))
            dal, dth, db = (float(x) for x in rng.uniform(-eang, eang, 3))

            def num(x, dx):
                if "q" in x:
                    return ("%r%s" if x[0] in "+-" else "%r+%s") % (dx, x)
                try:
                    return repr(float(x) + dx)
                except ValueError:
                    return "%s+%r" % (x, dx)
            if k in hay:
                line = "hayati %r %s %s %s" % (db, num(a, da), num(al, dal), num(th, dth))
            else:
                line = "link %s %s %s %s" % (num(d, dd), num(a, da), num(al, dal), num(th, dth))
            k += 1
        out.append(line)
    return "\n".join(out) + "\n"


def write(name, text):
    p = os.path.join(TMP, name)
    with open(p, "w") as f:
        f.write(text)
    return p


def fk(robot, q):
    inp = "".join(" ".join(repr(float(x)) for x in r) + "\n" for r in q)
    p = subprocess.run([DH, "fk", robot, "-f", "plain", "--limits", "ignore"], input=inp, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    return np.array([[float(x) for x in l.split()] for l in p.stdout.splitlines()])


def records(q, T):
    return "".join(" ".join(repr(float(x)) for x in np.concatenate([a, b])) + "\n" for a, b in zip(q, T))


def calib(robot, rec, *opts):
    p = subprocess.run([DH, "calib", robot, "-f", "json", "--limits", "ignore", *opts], input=rec, capture_output=True, text=True)
    return p.returncode, (json.loads(p.stdout) if p.stdout else None), p.stderr


def rot_noise(T, s):
    """T (16) with its rotation turned by a random small rotation vector of sigma s per axis"""
    T = T.reshape(4, 4).copy()
    w = rng.normal(0, s, 3)
    th = np.linalg.norm(w)
    K = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]) / th
    R = np.eye(3) + math.sin(th) * K + (1 - math.cos(th)) * K @ K
    T[:3, :3] = T[:3, :3] @ R
    return T.reshape(16)


def reach(robot):
    """sum of |a| and |d| of the nominal file (the arm's reach bound)"""
    info = json.loads(subprocess.run([DH, "info", robot, "-f", "json"], capture_output=True, text=True).stdout)
    return sum(abs(l["a"]) + abs(l["d"]) for l in info["links"])


ARMS = [("robots/ur5.dh", 6, [1, 2]), ("robots/puma560.dh", 6, []), ("robots/panda.dh", 7, []), ("robots/arm6.dh", 6, [])]

# noiseless: the holdout poses match the perturbed arm to 1e-9 m and 1e-9 rad
for robot, nq, hay in ARMS:
    name = os.path.basename(robot)[:-3]
    true = write(name + "_true.dh", perturb(open(robot).read(), hay))
    qf, qh = rng.uniform(-2.5, 2.5, (60, nq)), rng.uniform(-2.5, 2.5, (40, nq))
    hold = write(name + "_hold.txt", records(qh, fk(true, qh)))
    out = os.path.join(TMP, name + "_cal.dh")
    rc, j, err = calib(robot, records(qf, fk(true, qf)), "--holdout", hold, "--write", out)
    if not tap.check(rc == 0 and j, f"calib {name}: runs", err):
        continue
    h = j["holdout_rms"]["after"]
    tap.check(h["max_position"] < 1e-9 and h["max_orientation"] < 1e-9,
              f"calib {name}: noiseless holdout poses match to 1e-9 m, 1e-9 rad", h)
    tap.check(j["holdout_rms"]["before"]["max_position"] > 1e-3, f"calib {name}: the nominal misses by over 1 mm", j["holdout_rms"]["before"])
    tap.check(j["unidentifiable"] == [], f"calib {name}: every link parameter identifiable", j["unidentifiable"])
    L = reach(robot)
    worst = max(abs(x["value"]) for x in j["params"] if x["name"][0] in "ad" and not x["name"].startswith("alpha"))
    tap.check(worst < L, f"calib {name}: no length above the reach {L:.3g} m", worst)
    # the corrected file: fk of it is the perturbed arm's
    err = np.max(np.abs(fk(out, qh) - fk(true, qh)))
    tap.check(err < 1e-9, f"calib {name}: fk of the written file matches the perturbed arm", err)
    if hay:
        p = subprocess.run([DH, "info", out], capture_output=True, text=True)
        tap.check("beta" in p.stdout and j["hayati"] == [2, 3], f"calib {name}: writes links 2, 3 as hayati links", p.stdout)
        st = " ".join(["0.3"] * (3 * nq))
        p = subprocess.run([DH, "id", out, *st.split(), "-f", "plain"], capture_output=True, text=True)
        tap.check(p.returncode == 0 and len(p.stdout.split()) == nq, f"calib {name}: dyn loads the written file", p.stderr)
        T0 = fk(true, [[0.3, -1.2, 1.1, -0.6, 0.8, 0.4]])[0]
        p = subprocess.run([DH, "ik", out, *(repr(float(x)) for x in T0), "-f", "json"], capture_output=True, text=True)
        qs = json.loads(p.stdout)["q"] if p.returncode == 0 else None
        tap.check(qs is not None and np.max(np.abs(fk(true, [qs])[0] - T0)) < 1e-9, f"calib {name}: ik with the written file reaches the perturbed arm's pose", p.stderr)

# ur5 data shared by the tests below
ur5 = "robots/ur5.dh"
true = write("ur5n_true.dh", perturb(open(ur5).read(), [1, 2]))
L = reach(ur5)

# plain DH on the same data: the common normal of the parallel axes runs away
qf = rng.uniform(-2.5, 2.5, (80, 6))
rec = records(qf, fk(true, qf))
rc, j, err = calib(ur5, rec, "--no-hayati")
dmax = max(abs(x["value"]) for x in j["params"] if x["name"][0] == "d")
tap.check(rc == 0 and dmax > 10 * L, f"calib --no-hayati: DH's d runs away (max |d| = {dmax:.3g} m, reach {L:.3g} m)", j)
rc, j, err = calib(ur5, rec)
dmax = max(abs(x["value"]) for x in j["params"] if x["name"][0] == "d")
tap.check(rc == 0 and dmax < L and "hayati" in err, "calib: hayati links keep every d small and say so", (dmax, err))

# noise: holdout rms = sigma sqrt(3 (1 + p / (6 N))) for position and for orientation
sp, so, N = 1e-4, 1e-4, 300
qf, qh = rng.uniform(-2.5, 2.5, (N, 6)), rng.uniform(-2.5, 2.5, (N, 6))
Tf, Th = fk(true, qf), fk(true, qh)
for T in (Tf, Th):
    for i in range(len(T)):
        T[i] = rot_noise(T[i], so)
        T[i][[3, 7, 11]] += rng.normal(0, sp, 3)
hold = write("ur5n_hold.txt", records(qh, Th))
rc, j, err = calib(ur5, records(qf, Tf), "--holdout", hold)
p = len(j["params"]) - len(j["unidentifiable"])
want = math.sqrt(3 * (1 + p / (6 * N)))
h = j["holdout_rms"]["after"]
tap.check(abs(h["position"] / (sp * want) - 1) < 0.2, f"calib: noisy holdout position rms within 20% of sigma*{want:.4f}", h)
tap.check(abs(h["orientation"] / (so * want) - 1) < 0.2, f"calib: noisy holdout orientation rms within 20% of sigma*{want:.4f}", h)
sig = {x["name"]: x["sigma"] for x in j["params"]}
tap.check(all(s is not None and 0 < s < 1e-3 for s in sig.values()), "calib: every sigma is stated and small under noise", sig)
cr = j["correlations"]
tap.check(len(cr) == 5 and all(abs(cr[i]["r"]) >= abs(cr[i + 1]["r"]) for i in range(4)) and all(abs(x["r"]) <= 1 for x in cr),
          "calib: the 5 strongest correlations, strongest first", cr)

# a poor data set: q3 never moves.  between the rotations q2 and q4 the arm is then one
# constant transform (6 degrees of freedom) made of the 8 parameters of hayati links 2, 3
# and theta4, d4 (Rz(theta4) Tz(d4) commute with Rz(q4)): exactly 4 of those 10 are
# unidentifiable, and nothing else
qp = rng.uniform(-2.5, 2.5, (80, 6))
qp[:, 2] = 0.7
rc, j, err = calib(ur5, records(qp, fk(true, qp)))
hidden = {"theta2", "a2", "alpha2", "beta2", "theta3", "a3", "alpha3", "beta3", "theta4", "d4"}
u = set(j["unidentifiable"])
tap.check(len(u) == 4 and u <= hidden, "calib: q3 never moved leaves 4 of the 10 parameters between axes 2 and 4 unidentifiable", j["unidentifiable"])
qp[:, 2] = rng.uniform(-2.5, 2.5, 80)
rc, j2, err = calib(ur5, records(qp, fk(true, qp)))
tap.check(j2["unidentifiable"] == [], "calib: the same poses with q3 moving leave none", j2["unidentifiable"])
held = {x["name"]: x for x in j["params"] if x["name"] in u}
tap.check(all(x["value"] == x["nominal"] and x["sigma"] is None for x in held.values()), "calib: unidentifiable parameters are held at nominal", held)

# --fix holds a parameter, --free base adds six
rc, j, err = calib(ur5, rec, "--fix", "a2,link5")
v = {x["name"]: x for x in j["params"]}
tap.check("a2" not in v and "d5" not in v and "theta5" not in v and "a3" in v, "calib --fix a2,link5: those are left out", list(v))
rc, j, err = calib(ur5, rec, "--free", "base")
tap.check(sum(1 for x in j["params"] if x["name"].startswith("base.")) == 6 and len(j["unidentifiable"]) > 0,
          "calib --free base: six more, redundant with link 1 (reported)", j["unidentifiable"])

# --measure position with an unknown tool offset (--free tool.x,tool.y,tool.z)
probe = write("ur5p_true.dh", open(true).read() + "tool probe tx 0.05 ty -0.02 tz 0.1\n")
qf, qh = rng.uniform(-2.5, 2.5, (80, 6)), rng.uniform(-2.5, 2.5, (40, 6))
Pf, Ph = fk(probe, qf)[:, [3, 7, 11]], fk(probe, qh)[:, [3, 7, 11]]
hold = write("ur5p_hold.txt", records(qh, Ph))
rc, j, err = calib(ur5, records(qf, Pf), "--measure", "position", "--free", "tool.x,tool.y,tool.z", "--holdout", hold)
tap.check(rc == 0 and j["holdout_rms"]["after"]["max_position"] < 1e-9, "calib --measure position: a measured point with an unknown tool offset", (err, j and j["holdout_rms"]))

# --plan N: N configurations inside the limits whose identification is better conditioned
# than N random ones: the largest sigma under the same noise is smaller
def plan(robot, n, *opts):
    p = subprocess.run([DH, "calib", robot, "--plan", str(n), "-f", "plain", *opts], capture_output=True, text=True)
    return p.returncode, np.array([[float(x) for x in l.split()] for l in p.stdout.splitlines()])


def worst_sigma(robot, truef, q):
    T = fk(truef, q)
    for i in range(len(T)):
        T[i] = rot_noise(T[i], 1e-4)
        T[i][[3, 7, 11]] += rng.normal(0, 1e-4, 3)
    rc, j, err = calib(robot, records(q, T))
    return max(x["sigma"] for x in j["params"] if x["sigma"] is not None)


rc, qp = plan(ur5, 12)
tap.check(rc == 0 and qp.shape == (12, 6), "calib --plan 12: twelve q records", qp.shape)
ws_plan = np.median([worst_sigma(ur5, true, qp) for _ in range(3)])
ws_rand = np.median([worst_sigma(ur5, true, rng.uniform(-math.pi, math.pi, (12, 6))) for _ in range(3)])
tap.check(ws_plan < ws_rand, f"calib --plan: largest sigma {ws_plan:.3g} below random poses' {ws_rand:.3g}", (ws_plan, ws_rand))
rc, qp = plan("robots/panda.dh", 8, "--seed", "7")
info = json.loads(subprocess.run([DH, "info", "robots/panda.dh", "-f", "json"], capture_output=True, text=True).stdout)
lim = np.array(info["limits"])
tap.check(rc == 0 and np.all(qp >= lim[:, 0]) and np.all(qp <= lim[:, 1]), "calib --plan: inside the limits (panda)", qp)
rc2, qp2 = plan("robots/panda.dh", 8, "--seed", "7")
tap.check(np.array_equal(qp, qp2), "calib --plan: the same seed gives the same plan", "")

# a d at parallel axes moves to the next link (alpha 180 flips its sign): the hayati form
# of the same arm, fk unchanged
u2 = write("ur5_d2.dh", open(ur5).read().replace("link  0         -0.425       0    q2", "link  0.05      -0.425     180    q2"))
qf = rng.uniform(-2.5, 2.5, (40, 6))
out = os.path.join(TMP, "ur5_d2_cal.dh")
rc, j, err = calib(u2, records(qf, fk(u2, qf)), "--write", out)
links = [l for l in open(out).read().splitlines() if l.startswith(("link", "hayati"))]
e = np.max(np.abs(fk(out, qf) - fk(u2, qf)))
tap.check(rc == 0 and links[1].startswith("hayati 0 ") and links[3].split()[1] == "0.059149999999999994" and e < 1e-14,
          "calib: d2 = 0.05 at alpha2 = 180 moves into d4 (0.10915 - 0.05), same fk", (links, e))

# 1000 poses of a six-joint arm: under 1 s of cpu
qf = rng.uniform(-2.5, 2.5, (1000, 6))
rec = records(qf, fk(true, qf))
t0 = resource.getrusage(resource.RUSAGE_CHILDREN)
rc, j, err = calib(ur5, rec)
t1 = resource.getrusage(resource.RUSAGE_CHILDREN)
cpu = (t1.ru_utime - t0.ru_utime) + (t1.ru_stime - t0.ru_stime)
tap.check(rc == 0 and j["samples"] == 1000 and cpu < 1.0, f"calib: 1000 poses in {cpu:.3f} s of cpu (< 1 s)", err)

sys.exit(tap.done())
