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


def mimic_map_tree(urdf, nq):
    """mimic_map of the joints named qK or with a <mimic> (a --tree export also has jI)"""
    root = ET.fromstring(urdf)
    keep = [j for j in root.findall("joint") if j.get("type") != "fixed" and
            (j.find("mimic") is not None or re.fullmatch(r"q\d+", j.get("name")))]
    for j in root.findall("joint"):
        if j not in keep:
            root.remove(j)
    return mimic_map(ET.tostring(root, encoding="unicode"), nq)


def recs(Q):
    return "".join(" ".join(repr(float(x)) for x in q) + "\n" for q in Q)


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
        if pin is None:
            tap.skip(f"urdf --tree {name}: pin's tool frame with the dropped couplings put back", "pinocchio is not installed")
            return
        # the open tree with each independent joint jI set to its link's coupling: dhsolve's tool
        inf = info(path)
        n = inf["n"]
        g = {}
        for i, l in enumerate(inf["links"]):
            row = np.zeros(n)
            for qn, c in l["coupling"].items():
                row[int(qn[1:]) - 1] = c
            g[f"j{i + 1}"] = row
        g.update({k: v for k, v in mimic_map_tree(tree, n).items()})
        model = pin.buildModelFromXML(tree)
        data = model.createData()
        fid = model.getFrameId(inf["tool"])
        Q = rng.uniform(-np.pi, np.pi, (6, n))
        T = rows(run(["fk", path], recs(Q))[1])
        bad = []
        for s_, q in enumerate(Q):
            qp, _ = pin_q(model, g, q)
            pin.framesForwardKinematics(model, data, qp)
            if not close(data.oMf[fid].homogeneous.reshape(16), T[s_], TOL):
                bad.append(f"state {s_}: off by {worst(data.oMf[fid].homogeneous.reshape(16), T[s_])}")
        tap.check(not bad, f"urdf --tree {name}: pin's tool frame, the dropped couplings put back, equals dhsolve's fk", "\n".join(bad))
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
    T = rows(run(["fk", path], recs(Q))[1])
    J = rows(run(["jac", path], recs(Q))[1])
    dyn = inf.get("dynamics")
    if dyn:
        Dd = rows(run(["dyn", path, "--rigid"], recs(np.hstack([Q, np.zeros_like(Q)])))[1])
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


# ---- import: numpy's FK of the URDF itself ----

def rpy_R(r, p, y):
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def homog(R, p):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def urdf_chain(urdf, tip):
    """the joints from the root to tip, each (type, origin 4x4, unit axis)"""
    root = ET.fromstring(urdf)
    by_child = {j.find("child").get("link"): j for j in root.findall("joint")}
    chain, link = [], tip
    while link in by_child:
        j = by_child[link]
        o = j.find("origin")
        xyz = [float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()]
        rpy = [float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()]
        a = j.find("axis")
        ax = np.array([float(v) for v in (a.get("xyz") if a is not None else "1 0 0").split()])
        chain.append((j.get("type"), homog(rpy_R(*rpy), xyz), ax / np.linalg.norm(ax), j.get("name")))
        link = j.find("parent").get("link")
    return chain[::-1]


def urdf_fk(chain, q):
    T, k = np.eye(4), 0
    for typ, X, u, _ in chain:
        T = T @ X
        if typ == "fixed":
            continue
        v = q[k]
        k += 1
        if typ == "prismatic":
            M = homog(np.eye(3), u * v)
        else:
            K = np.array([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
            M = homog(np.eye(3) + np.sin(v) * K + (1 - np.cos(v)) * K @ K, [0, 0, 0])
        T = T @ M
    return T


def moving(chain):
    return [c for c in chain if c[0] != "fixed"]


def states(chain, count):
    Q = []
    for _ in range(count):
        Q.append([rng.uniform(-0.4, 0.4) if c[0] == "prismatic" else rng.uniform(-np.pi, np.pi) for c in moving(chain)])
    return np.array(Q)


def fk_rows(robot, Q):
    rc, out, err = run(["fk", robot, "--limits", "ignore"], recs(Q))
    return rows(out) if rc == 0 and out.strip() else np.zeros((0, 16))


def import_case(name, tip, tmp):
    path = f"tests/urdf/{name}.urdf"
    urdf = open(path).read()
    chain = urdf_chain(urdf, tip)
    Q = states(chain, 8)
    want = np.array([urdf_fk(chain, q).reshape(16) for q in Q])
    args = ["import", path] + (["--tip", tip] if tip != default_tip(urdf) else [])
    for conv in ("standard", "modified"):
        rc, text, err = run(args + ["--convention", conv])
        robot = os.path.join(tmp, f"{name}-{conv}.dh")
        open(robot, "w").write(text)
        got = fk_rows(robot, Q)
        tap.check(rc == 0 and close(got, want, 1e-12), f"import {name} ({conv}): fk equals the URDF's own FK within 1e-12 at 8 random states",
                  f"rc {rc} {err}\nworst {worst(got, want)}")
        notes = [l for l in text.splitlines() if l.startswith("note")]
        tap.check(len(notes) >= 4 and all(f"'{c[3]}'" in text for c in moving(chain)),
                  f"import {name} ({conv}): notes say the choices and name every URDF joint", "\n".join(notes))
        # round trip: urdf of the imported robot, its FK from the URDF text again
        rc2, back, err2 = run(["urdf", robot])
        bchain = urdf_chain(back, default_tip(back))
        got2 = np.array([urdf_fk(bchain, q).reshape(16) for q in Q])
        tap.check(rc2 == 0 and close(got2, want, 1e-12), f"import {name} ({conv}) | urdf: the URDF's FK is the original's within 1e-12",
                  f"{err2}\nworst {worst(got2, want)}")
        limits = {c[3]: c for c in moving(chain)}
        root = ET.fromstring(urdf)
        lim = [(j.get("name"), float(j.find("limit").get("lower")), float(j.find("limit").get("upper")))
               for j in root.findall("joint") if j.get("name") in limits and j.get("type") in ("revolute", "prismatic")]
        lines = [l.split() for l in text.splitlines() if l.startswith("limit")]
        tap.check(len(lines) == len(lim) and all(float(l[2]) == lo and float(l[3]) == hi for l, (_, lo, hi) in zip(lines, lim)),
                  f"import {name} ({conv}): the URDF's limits carried", f"{lines}\n{lim}")
        if pin is None:
            tap.skip(f"import {name} ({conv}): D equals pin's mass matrix of the URDF", "pinocchio is not installed")
            continue
        model = pin.buildModelFromXML(urdf)
        data = model.createData()
        Dd = rows(run(["dyn", robot, "--limits", "ignore"], recs(np.hstack([Q, np.zeros_like(Q)])))[1])
        n = Q.shape[1]
        bad = []
        names = [c[3] for c in moving(chain)]
        for s_, q in enumerate(Q):
            qp = pin.neutral(model)
            for k, nm in enumerate(names):
                jm = model.joints[model.getJointId(nm)]
                if jm.nq == 2:
                    qp[jm.idx_q], qp[jm.idx_q + 1] = np.cos(q[k]), np.sin(q[k])
                else:
                    qp[jm.idx_q] = q[k]
            M = pin.crba(model, data, qp)
            M = np.triu(M) + np.triu(M, 1).T
            idx = [model.joints[model.getJointId(nm)].idx_v for nm in names]
            M = M[np.ix_(idx, idx)]
            if not close(Dd[s_][: n * n], M.reshape(-1), 1e-9):
                bad.append(f"state {s_}: D off by {worst(Dd[s_][: n * n], M.reshape(-1))}")
        tap.check(not bad, f"import {name} ({conv}): D equals pin's mass matrix of the URDF at 8 random states", "\n".join(bad))


def default_tip(urdf):
    root = ET.fromstring(urdf)
    parents = {j.find("parent").get("link") for j in root.findall("joint")}
    leaves = [l.get("name") for l in root.findall("link") if l.get("name") not in parents]
    return leaves[0] if len(leaves) == 1 else None


with tempfile.TemporaryDirectory() as tmp:
    for name, tip in (("ur5", "ee_link"), ("panda", "panda_hand"), ("gantry", "tcp"), ("tilted", "tip")):
        import_case(name, tip, tmp)

    # shipped robots: urdf then import then fk, both conventions
    for r in robots:
        name = os.path.basename(r)[:-3]
        if name in REFUSED:
            continue
        n = info(r)["n"]
        rc, urdf, _ = run(["urdf", r])
        u = os.path.join(tmp, name + ".urdf")
        open(u, "w").write(urdf)
        chain = urdf_chain(urdf, default_tip(urdf))
        Q = states(chain, 6)
        want = fk_rows(r, Q)
        ok = True
        for conv in ("standard", "modified"):
            rc, text, err = run(["import", u, "--convention", conv])
            back = os.path.join(tmp, f"{name}-{conv}.dh")
            open(back, "w").write(text)
            got = fk_rows(back, Q)
            ok &= rc == 0 and close(got, want, 1e-12)
        tap.check(ok, f"urdf {name} | import (standard, modified): fk equal within 1e-12 at 6 random states", err)

sys.exit(tap.done())
