"""Hayati (Hayati-Mirmirani) links: beta = 0 is the DH link with d = 0; fk against the
closed form, jac against a central difference of fk, Newton-Euler against Lagrange."""
import math
import os
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import tap  # noqa: E402

DH = os.environ.get("DHSOLVE", "./dhsolve")
TMP = tempfile.mkdtemp(prefix="dh_hayati_")

UR5 = open("robots/ur5.dh").read()
PANDA = open("robots/panda.dh").read()


def hayatify(text, rows, betas):
    """the robot file with link lines rows (0-based among link lines) written as hayati"""
    out, k = [], 0
    for line in text.splitlines():
        w = line.split()
        if w and w[0] == "link":
            if k in rows:
                line = "hayati %s %s %s %s" % (betas[rows.index(k)], w[2], w[3], w[4])
            k += 1
        out.append(line)
    return "\n".join(out) + "\n"


def write(name, text):
    p = os.path.join(TMP, name)
    with open(p, "w") as f:
        f.write(text)
    return p


def run(verb, robot, rows, *opts):
    inp = "".join(" ".join(repr(float(x)) for x in r) + "\n" for r in rows)
    p = subprocess.run([DH, verb, robot, "-f", "plain", *opts], input=inp, capture_output=True, text=True)
    if p.returncode:
        raise RuntimeError(p.stderr)
    return np.array([[float(x) for x in l.split()] for l in p.stdout.splitlines()])


rng = np.random.default_rng(13)
qs = rng.uniform(-2, 2, (20, 6))

# beta = 0 against link d = 0 (ur5 links 2, 3 have d = 0)
ur5_h0 = write("ur5_h0.dh", hayatify(UR5, [1, 2], ["0", "0"]))
for verb in ("fk", "jac"):
    a = run(verb, "robots/ur5.dh", qs)
    b = run(verb, ur5_h0, qs)
    tap.check(np.max(np.abs(a - b)) <= 1e-15, f"{verb}: hayati beta 0 is the dh link d 0", np.max(np.abs(a - b)))
st = np.hstack([qs, rng.uniform(-1, 1, (20, 12))])
a = run("id", "robots/ur5.dh", st)
b = run("id", ur5_h0, st)
tap.check(np.max(np.abs(a - b)) <= 1e-12, "id: hayati beta 0 is the dh link d 0", np.max(np.abs(a - b)))


def rx(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def ry(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1.0]])


def rz(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def tr(x, y, z):
    T = np.eye(4)
    T[:3, 3] = [x, y, z]
    return T


# fk of ur5 with beta 0.7 deg, -1.1 deg against the product of elementary transforms
betas = [0.7, -1.1]
ur5_h = write("ur5_h.dh", hayatify(UR5, [1, 2], [str(b) for b in betas]))
links = [(0.089159, 0, 90, None), (None, -0.425, 0, betas[0]), (None, -0.39225, 0, betas[1]),
         (0.10915, 0, 90, None), (0.09465, 0, -90, None), (0.0823, 0, 0, None)]
fk = run("fk", ur5_h, qs)
err = 0
for q, got in zip(qs, fk):
    T = np.eye(4)
    for (d, a, al, be), th in zip(links, q):
        if be is None:
            T = T @ rz(th) @ tr(0, 0, d) @ tr(a, 0, 0) @ rx(math.radians(al))
        else:
            T = T @ rz(th) @ tr(a, 0, 0) @ rx(math.radians(al)) @ ry(math.radians(be))
    err = max(err, np.max(np.abs(T.reshape(16) - got)))
tap.check(err < 1e-14, "fk: standard hayati links are Rz(theta) Tx(a) Rx(alpha) Ry(beta)", err)

# the info verb shows them
p = subprocess.run([DH, "info", ur5_h], capture_output=True, text=True)
tap.check(p.returncode == 0 and "beta 0.7" in p.stdout and "beta -1.1" in p.stdout, "info: hayati links show beta", p.stdout)


def jac_vs_fd(robot, nq, what):
    q = rng.uniform(-1.5, 1.5, (5, nq))
    J = run("jac", robot, q)
    h = 1e-6
    worst = 0
    for k in range(len(q)):
        Jn = np.zeros((6, nq))
        for j in range(nq):
            qp, qm = q[k].copy(), q[k].copy()
            qp[j] += h
            qm[j] -= h
            Tp, Tm = run("fk", robot, [qp, qm])
            Tp, Tm = Tp.reshape(4, 4), Tm.reshape(4, 4)
            Jn[:3, j] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
            T0 = run("fk", robot, [q[k]])[0].reshape(4, 4)
            W = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ T0[:3, :3].T
            Jn[3:, j] = [W[2, 1], W[0, 2], W[1, 0]]
        worst = max(worst, np.max(np.abs(Jn - J[k].reshape(6, nq))))
    tap.check(worst < 1e-8, f"jac: {what} against a central difference of fk", worst)


jac_vs_fd(ur5_h, 6, "standard hayati ur5")
panda_h = write("panda_h.dh", hayatify(PANDA, [2, 5], ["0.9", "-0.4"]))
jac_vs_fd(panda_h, 7, "modified hayati panda")

# modified: beta 0 is d 0 (panda link 6 has d = 0)
panda_h0 = write("panda_h0.dh", hayatify(PANDA, [5], ["0"]))
q7 = rng.uniform(-1, 1, (10, 7))
a, b = run("fk", "robots/panda.dh", q7), run("fk", panda_h0, q7)
tap.check(np.max(np.abs(a - b)) <= 1e-15, "fk: modified hayati beta 0 is the dh link d 0", np.max(np.abs(a - b)))

# newton-euler against lagrange on hayati robots
for robot, nq, what in ((ur5_h, 6, "ur5"), (panda_h, 7, "panda")):
    st = np.hstack([rng.uniform(-1, 1, (10, nq)), rng.uniform(-1, 1, (10, 2 * nq))])
    ne = run("id", robot, st, "--method", "newton-euler", "--rigid")
    la = run("id", robot, st, "--method", "lagrange", "--rigid")
    tap.check(np.max(np.abs(ne - la)) < 1e-9, f"id: newton-euler is lagrange on a hayati {what}", np.max(np.abs(ne - la)))
    # and beta changes them (the test can fail)
    base = run("id", robot.replace("_h.dh", "_h0.dh") if robot == ur5_h else "robots/panda.dh", st, "--rigid")
    tap.check(np.max(np.abs(ne - base)) > 1e-4, f"id: beta moves the torques of {what}", np.max(np.abs(ne - base)))

# beta takes no joint variable
bad = write("bad.dh", hayatify(UR5, [1], ["q2"]))
p = subprocess.run([DH, "info", bad], capture_output=True, text=True)
tap.check(p.returncode != 0 and "beta" in p.stderr and ":18:8:" in p.stderr, "a joint variable in beta is an error with its line", p.stderr)

sys.exit(tap.done())
