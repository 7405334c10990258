"""Numerical robustness (issue 6, item 4): near singularities, huge and tiny links, the
largest robots the format allows, huge joint values.  Each check compares dhsolve with a
closed form written here (planar arms: T, J and det J in a few lines) or with an invariant
(scale, rank of a planar arm); no NaN may come out of finite input.  Fixed seeds.  TAP."""
import json
import math
import os
import random
import subprocess
import sys
import tempfile

import tap
from tap import check as ok

D = os.environ.get("DHSOLVE", "./dhsolve")
TMP = tempfile.mkdtemp(prefix="dhnum.")


def run(args, stdin=""):
    p = subprocess.run([D] + args, input=stdin, capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def records(verb, robot, qs, *opts):
    """json objects of one record per q (a list of lists of floats)"""
    text = "".join(" ".join(repr(float(x)) for x in q) + "\n" for q in qs)
    rc, out, err = run([verb, robot, "-f", "json", "--limits", "ignore", *opts], text)
    if rc != 0:
        raise RuntimeError(f"{verb} {robot}: exit {rc}: {err[:300]}")
    return [json.loads(line) for line in out.splitlines()]


def write_robot(name, lines):
    path = os.path.join(TMP, name + ".dh")
    with open(path, "w") as f:
        f.write("format 1\nrobot %s\nconvention standard\n" % name)
        f.write("\n".join(lines) + "\n")
    return path


def has_nan(x):
    """NaN anywhere; json null is how NaN/inf print, so null counts too except `condition`"""
    if isinstance(x, dict):
        return any(has_nan(v) for k, v in x.items() if k != "condition")
    if isinstance(x, list):
        return any(has_nan(v) for v in x)
    return x is None or (isinstance(x, float) and not math.isfinite(x))


def planar(a, q):
    """tool position and the x, y rows of J of a planar arm with link lengths a"""
    phi = [sum(q[: i + 1]) for i in range(len(q))]
    x = sum(ai * math.cos(p) for ai, p in zip(a, phi))
    y = sum(ai * math.sin(p) for ai, p in zip(a, phi))
    jx = [-sum(a[j] * math.sin(phi[j]) for j in range(i, len(a))) for i in range(len(a))]
    jy = [sum(a[j] * math.cos(phi[j]) for j in range(i, len(a))) for i in range(len(a))]
    return x, y, jx, jy


# ---- 1. approaching the elbow singularity of a two-link arm: sigma_min down to 1e-14 ----
# J_xy = [[-l1 s1 - l2 s12, -l2 s12], [l1 c1 + l2 c12, l2 c12]], det = l1 l2 sin q2, so
# sigma_1 sigma_2 = l1 l2 |sin q2| and sigma_2 = l1 l2 |sin q2| / sigma_1.  a backward stable
# SVD gets sigma_2 to within a few eps * sigma_1; rank 2 exactly when sigma_2 > tol sigma_1.
l1, l2 = 1.0, 0.8
p2 = write_robot("two", ["task x y", f"link 0 {l1!r} 0 q1", f"link 0 {l2!r} 0 q2"])
q2s = [10.0 ** -k for k in range(1, 17)] + [0.0, math.pi, math.pi - 1e-9]
recs = records("rank", p2, [[0.3, q2] for q2 in q2s])
eps = 2.0 ** -52
for q2, r in zip(q2s, recs):
    s1, s2 = r["sigma"]
    exact2 = l1 * l2 * abs(math.sin(q2)) / s1
    ratio = exact2 / s1
    err_ok = abs(s2 - exact2) <= 8 * eps * s1
    # the decision is stable where the exact ratio is a factor 10 from the tolerance
    want = 2 if ratio > 1e-9 else 1 if ratio < 1e-11 else r["rank"]
    ok(err_ok and r["rank"] == want and not has_nan(r),
       f"two-link arm q2 = {q2:.3g}: sigma_min {s2:.6g} (exact {exact2:.6g}), rank {r['rank']}",
       f"{r}")

# ---- 2. the same arm scaled from 1e-6 m to 1e3 m: sigma scale, rank and lost do not ----
base = records("rank", p2, [[0.3, 1e-3], [0.3, 1e-12], [0.3, 0.7]])
for s in [1e-6, 1e-3, 1e3]:
    ps = write_robot("two_s", ["task x y", f"link 0 {l1 * s!r} 0 q1", f"link 0 {l2 * s!r} 0 q2"])
    got = records("rank", ps, [[0.3, 1e-3], [0.3, 1e-12], [0.3, 0.7]])
    good = all(g["rank"] == b["rank"] and
               all(abs(x / s - y) <= 1e-12 * b["sigma"][0] for x, y in zip(g["sigma"], b["sigma"]))
               and not has_nan(g) for g, b in zip(got, base))
    ok(good, f"two-link arm scaled by {s:g}: sigma / {s:g} and rank as at scale 1",
       f"{got}\n{base}")

# ---- 3. n at the maximum: 128 coordinates over 1024 links, link lengths 1e-6 m to 1e3 m ----
# a planar arm: every coordinate turns one revolute link followed by seven fixed links
# (theta 0, so the fixed links only lengthen it); task x y rz: rank 3, and all six rows
# rank 3 as well (vz, wx, wy stay zero).
rng = random.Random(6)
lengths = [10.0 ** (-6 + 9 * i / 1023) for i in range(1024)]
lines = []
for k in range(128):
    for j in range(8):
        a = lengths[8 * k + j]
        lines.append(f"link 0 {a!r} 0 q{k + 1}" if j == 0 else f"link 0 {a!r} 0 0")
big = write_robot("planar1024", ["task x y rz"] + lines)
rc, out, err = run(["info", big])
ok(rc == 0 and "coordinates 128" in out and "links       1024" in out,
   "1024 links and 128 coordinates load", err)
# the arm folded back and forth, so the tip stays near the base and each link matters
qs = [[rng.uniform(-math.pi, math.pi) for _ in range(128)] for _ in range(3)]
fk = records("fk", big, qs)
jac = records("jac", big, qs)
rank = records("rank", big, qs)
rank6 = records("rank", big, qs, "--task", "x,y,z,rx,ry,rz")
total = sum(lengths)
for i, q in enumerate(qs):
    a = [sum(lengths[8 * k: 8 * k + 8]) for k in range(128)]
    x, y, jx, jy = planar(a, q)
    T = fk[i]["T"]
    J = jac[i]["J"]
    pos_ok = abs(T[0][3] - x) <= 1e-13 * total and abs(T[1][3] - y) <= 1e-13 * total
    jac_ok = all(abs(J[0][c] - jx[c]) <= 1e-13 * total and abs(J[1][c] - jy[c]) <= 1e-13 * total
                 and J[5][c] == 1 and J[2][c] == 0 and J[3][c] == 0 and J[4][c] == 0
                 for c in range(128))
    ok(pos_ok and not has_nan(fk[i]), f"n = 128, 1024 links, record {i + 1}: T as the closed form",
       f"x {T[0][3]!r} vs {x!r}, y {T[1][3]!r} vs {y!r}")
    ok(jac_ok and not has_nan(jac[i]), f"n = 128, 1024 links, record {i + 1}: J as the closed form")
    ok(rank[i]["rank"] == 3 and rank[i]["full"] == 3 and not has_nan(rank[i])
       and rank6[i]["rank"] == 3 and rank6[i]["full"] == 6 and len(rank6[i]["null"]) == 125,
       f"n = 128, 1024 links, record {i + 1}: rank 3 of 3 on x y rz, 3 of 6 on all rows, 125 null motions",
       f"{rank[i]['rank']} {rank6[i]['rank']} {len(rank6[i]['null'])}")

# a spatial arm of 128 coordinates (alpha alternating 90 and 0): rank 6, finite
sp = write_robot("spatial128", [f"link {0.01 * (k % 3)!r} {0.05 + 0.001 * k!r} {90 * (k % 2)} q{k + 1}"
                                 for k in range(128)])
r = records("rank", sp, [[rng.uniform(-3, 3) for _ in range(128)] for _ in range(3)])
ok(all(x["rank"] == 6 and x["full"] == 6 and not has_nan(x) and math.isfinite(x["condition"]) for x in r),
   "spatial arm of 128 coordinates: rank 6, finite condition number", [x["rank"] for x in r])

# ---- 4. no NaN out of finite input: every shipped robot, huge and tiny joint values ----
robots = sorted(f for f in os.listdir("robots") if f.endswith(".dh"))
for name in robots:
    path = os.path.join("robots", name)
    rc, out, err = run(["info", path, "-f", "json"])
    if rc != 0:
        ok(False, f"{name}: info", err)
        continue
    n = json.loads(out)["n"]
    qs = []
    for mag in [0.0, 1e-300, 4.9e-324, 1e-8, 1.0, 1e6, 1e15, 1e100]:
        qs.append([mag * (1 if i % 2 else -1) for i in range(n)])
        qs.append([mag * rng.uniform(-1, 1) for _ in range(n)])
    bad = []
    for verb in ["fk", "jac", "rank"]:
        try:
            for q, rec in zip(qs, records(verb, path, qs)):
                if has_nan(rec):
                    bad.append(f"{verb} at {q[:3]}...: {json.dumps(rec)[:200]}")
        except RuntimeError as e:
            bad.append(str(e))
    ok(not bad, f"{name}: fk, jac, rank finite at joint values from 5e-324 to 1e100", "\n".join(bad[:5]))

# ---- 5. the six-joint arms at and near their singularities: rank decisions stable ----
# UR5: det J = a2 a3 s3 s5 (a2 c2 + a3 c23 + d5 s234) (scripts/); sigma_min ~ |q5| near the
# wrist singularity: rank 5 well inside tol, 6 well outside, at every scale of the arm
for s in [1e-6, 1.0, 1e3]:
    ur = write_robot("ur5s", [
        "angles deg",
        f"link {0.089159 * s!r} 0 90 q1", f"link 0 {-0.425 * s!r} 0 q2", f"link 0 {-0.39225 * s!r} 0 q3",
        f"link {0.10915 * s!r} 0 90 q4", f"link {0.09465 * s!r} 0 -90 q5", f"link {0.0823 * s!r} 0 0 q6"])
    q5s = [1e-2, 1e-4, 1e-6, 1e-14, 0.0]
    r = records("rank", ur, [[0.3, -1.2, 1.0, 0.4, q5, 0.7] for q5 in q5s])
    smax = r[0]["sigma"][0]
    lin = r[1]["sigma"][-1] / 1e-4     # d sigma_min / d q5 at the singularity
    good = True
    for q5, x in zip(q5s, r):
        pred = lin * q5
        ratio = pred / smax
        want = 6 if ratio > 1e-9 else 5 if ratio < 1e-11 else x["rank"]
        # sigma_min = c q5 (1 + O(q5)): proportional to 1e-4 for q5 <= 1e-6, down to the
        # rounding floor of a few eps * sigma_max
        close = q5 > 1e-6 or abs(x["sigma"][-1] - pred) <= 1e-4 * pred + 1e-14 * smax
        if x["rank"] != want or has_nan(x) or not close:
            good = False
    ok(good, f"UR5 scaled by {s:g}, q5 -> 0: sigma_min proportional to q5, rank 6 then 5",
       "\n".join(f"q5 {q5:g}: rank {x['rank']} sigma_min {x['sigma'][-1]:.6g}" for q5, x in zip(q5s, r)))

sys.exit(tap.done())
