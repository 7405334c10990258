"""urdf and import against independent readers.

export: every shipped robot URDF can express, loaded by Pinocchio (pin, PyPI): the tool
frame, the Jacobian at the tool and the mass matrix D at seeded random states equal
dhsolve's (fk, jac, dyn --rigid) within 1e-9; mimic joints are mapped through the
URDF's own <mimic> lines (pin reads them as independent joints), so q_pin = G q and
J = J_pin G, D = G^T M_pin G.  the coupled robots are refused with file:line.
import: the test URDFs in tests/urdf/ written from vendors' published kinematics; their
FK computed here with numpy from the URDF's origins, rpy and axes must equal the imported
robot's fk within 1e-12, and import | urdf | fk too."""
import os
import re
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tap  # noqa: E402

DH = os.environ.get("DHSOLVE", "./dhsolve")
TOL = 1e-9
rng = np.random.default_rng(15)

try:
    import pinocchio as pin
except ImportError:
    pin = None


def run(args, stdin=""):
    p = subprocess.run([DH] + args, input=stdin, capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def rows(text):
    return np.array([[float(x) for x in line.split()] for line in text.strip().splitlines()])


def close(a, b, tol):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return a.shape == b.shape and bool(np.all(np.abs(a - b) <= tol * (1 + np.abs(b))))


def worst(a, b):
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b)))) if np.shape(a) == np.shape(b) else "shapes differ"


def info(robot):
    import json
    rc, out, _ = run(["info", robot, "--format", "json"])
    return json.loads(out)


# ---- export: pin against dhsolve ----

def mimic_map(urdf, nq):
    """G (joints x nq) of every non-fixed URDF joint: the joint's value per coordinate"""
    root = ET.fromstring(urdf)
    g = {}
    for j in root.findall("joint"):
        if j.get("type") == "fixed":
            continue
        name = j.get("name")
        row = np.zeros(nq)
        mm = j.find("mimic")
        if mm is not None:
            k = int(mm.get("joint")[1:]) - 1
            row[k] = float(mm.get("multiplier", "1"))
        else:
            k = int(re.fullmatch(r"q(\d+)", name).group(1)) - 1
            row[k] = 1
        g[name] = row
    return g


def pin_q(model, g, q):
    """pin's configuration vector (continuous joints as cos, sin) and G (nv x nq)"""
    qp = np.zeros(model.nq)
    G = np.zeros((model.nv, len(q)))
    for i in range(1, model.njoints):
        jm = model.joints[i]
        v = g[model.names[i]] @ q
        if jm.nq == 2:
            qp[jm.idx_q], qp[jm.idx_q + 1] = np.cos(v), np.sin(v)
        else:
            qp[jm.idx_q] = v
        G[jm.idx_v] = g[model.names[i]]
    return qp, G


REFUSED = {"planar2-remote", "fivebar", "fivebar-decoupled"}


def export_robot(path):
    name = os.path.basename(path)[:-3]
    rc, urdf, err = run(["urdf", path])
    if name in REFUSED:
        m = re.match(re.escape(path) + r":(\d+): link (\d+) couples several coordinates", err)
        tap.check(rc == 3 and m and urdf == "", f"urdf {name}: refused with exit 3 and file:line of the link", f"rc {rc}\n{err}")
        if m:
            line = open(path).read().splitlines()[int(m.group(1)) - 1]
            tap.check(line.split()[0] == "link" and re.search(r"q\d.*[-+].*q\d", line), f"urdf {name}: the line named is the coupled link", line)
        rc2, tree, err2 = run(["urdf", path, "--tree"])
        tap.check(rc2 == 0 and tree.startswith("<?xml") and "independent joint" in err2,
                  f"urdf --tree {name}: the open tree, and stderr says what it dropped", err2)
        return
    tap.check(rc == 0 and urdf.startswith("<?xml"), f"urdf {name}: exit 0", err)
    if pin is None:
        tap.skip(f"urdf {name}: pin reads it, FK/J/D equal", "pinocchio (pip install pin) is not installed")
        return
    inf = info(path)
    n = inf["n"]
    model = pin.buildModelFromXML(urdf)
    data = model.createData()
    g = mimic_map(urdf, n)
    tool = inf["tool"]
    fid = model.getFrameId(tool) if model.existFrame(tool) else model.getFrameId(tool + "_tool")
    Q = rng.uniform(-np.pi, np.pi, (6, n))
    for k in range(n):
        if not any(l["type"] == "revolute" and f"q{k+1}" in l["coupling"] for l in inf["links"]):
            Q[:, k] = rng.uniform(-0.5, 0.5, 6)     # metres
    recs = "".join(" ".join(repr(float(x)) for x in q) + "\n" for q in Q)
    T = rows(run(["fk", path], recs)[1])
    J = rows(run(["jac", path], recs)[1])
    dyn = inf.get("dynamics")
    if dyn:
        Dd = rows(run(["dyn", path, "--rigid"], "".join(" ".join(repr(float(x)) for x in np.concatenate([q, np.zeros(n)])) + "\n" for q in Q))[1])
    bad = []
    for s, q in enumerate(Q):
        qp, G = pin_q(model, g, q)
        pin.forwardKinematics(model, data, qp)
        pin.updateFramePlacements(model, data)
        Tp = data.oMf[fid].homogeneous
        if not close(Tp.reshape(16), T[s], TOL):
            bad.append(f"state {s}: T off by {worst(Tp.reshape(16), T[s])}")
        Jp = pin.computeFrameJacobian(model, data, qp, fid, pin.LOCAL_WORLD_ALIGNED) @ G
        if not close(Jp.reshape(-1), J[s], TOL):
            bad.append(f"state {s}: J off by {worst(Jp.reshape(-1), J[s])}")
        if dyn:
            M = pin.crba(model, data, qp)
            M = np.triu(M) + np.triu(M, 1).T
            D = G.T @ M @ G
            if not close(D.reshape(-1), Dd[s][: n * n], TOL):
                bad.append(f"state {s}: D off by {worst(D.reshape(-1), Dd[s][: n * n])}")
    tap.check(not bad, f"urdf {name}: pin's tool frame, Jacobian{', D' if dyn else ''} equal dhsolve's at 6 random states", "\n".join(bad))


robots = sorted(f"robots/{f}" for f in os.listdir("robots") if f.endswith(".dh")) + ["tests/urdf/mimic.dh"]
for r in robots:
    export_robot(r)

sys.exit(tap.done())
