#!/usr/bin/env python3
"""test_pose.py - fk --rot, fk --links and jac --analytic against independent formulas.

The angle forms are checked by rebuilding R from them with numpy (Rz Ry Rx, Rz Ry Rz, the
quaternion's matrix, Rodrigues) and against the textbook atan2 formulas away from their
singularities; the A_i against the DH formula from the table and their product against
fk --all; Ja against a central difference of (position, angles) over q.  Fixed seeds.
"""
import json
import math
import os
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dhtap import check, done, run  # noqa: E402

def records(args, qs):
    rc, out, err = run(args + ['-f', 'json'], ''.join(' '.join(repr(float(x)) for x in q) + '\n' for q in qs))
    if rc != 0:
        raise RuntimeError('%s: status %d: %s' % (' '.join(args), rc, err))
    return [json.loads(line) for line in out.splitlines()]

def Rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])

def Ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])

def Rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])

def quat_matrix(q):
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])

def rodrigues(axis, th):
    k = np.array(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(th) * K + (1 - math.cos(th)) * K @ K

rng = np.random.default_rng(15)
ROBOTS = ['robots/ur5.dh', 'robots/puma560.dh', 'robots/stanford.dh', 'robots/panda.dh']

# ---- the four forms rebuild R, within their ranges ----
for robot in ROBOTS:
    info = json.loads(run(['info', robot, '-f', 'json'])[1])
    nq = info['n']
    qs = rng.uniform(-math.pi, math.pi, size=(40, nq))
    got = {f: records(['fk', robot, '--rot', f], qs) for f in ('rpy', 'zyz', 'quat', 'axis')}
    worst = {f: 0.0 for f in got}
    ranges = True
    textbook = 0.0
    for i in range(len(qs)):
        R = np.array(got['rpy'][i]['T'])[:3, :3]
        r, p, y = got['rpy'][i]['rpy']
        worst['rpy'] = max(worst['rpy'], np.abs(Rz(y) @ Ry(p) @ Rx(r) - R).max())
        ranges &= -math.pi <= r <= math.pi and -math.pi / 2 <= p <= math.pi / 2 and -math.pi <= y <= math.pi
        # the textbook formulas where cos(pitch) is well away from 0
        if math.hypot(R[0, 0], R[1, 0]) > 1e-3:
            tb = [math.atan2(R[2, 1], R[2, 2]), math.atan2(-R[2, 0], math.hypot(R[2, 1], R[2, 2])),
                  math.atan2(R[1, 0], R[0, 0])]
            textbook = max(textbook, max(abs(math.remainder(u - v, 2 * math.pi)) for u, v in zip(tb, (r, p, y))))
        a, b, c = got['zyz'][i]['zyz']
        worst['zyz'] = max(worst['zyz'], np.abs(Rz(a) @ Ry(b) @ Rz(c) - R).max())
        ranges &= 0 <= b <= math.pi and abs(a) <= math.pi and abs(c) <= math.pi
        if math.hypot(R[0, 2], R[1, 2]) > 1e-3:
            tb = [math.atan2(R[1, 2], R[0, 2]), math.acos(max(-1, min(1, R[2, 2]))), math.atan2(R[2, 1], -R[2, 0])]
            textbook = max(textbook, max(abs(math.remainder(u - v, 2 * math.pi)) for u, v in zip(tb, (a, b, c))))
        q = got['quat'][i]['quat']
        worst['quat'] = max(worst['quat'], np.abs(quat_matrix(q) - R).max(), abs(np.linalg.norm(q) - 1))
        ranges &= q[0] >= 0
        ax = got['axis'][i]['axis']
        worst['axis'] = max(worst['axis'], np.abs(rodrigues(ax[:3], ax[3]) - R).max(), abs(np.linalg.norm(ax[:3]) - 1))
        ranges &= 0 <= ax[3] <= math.pi
        # axis and quaternion are one rotation: (cos th/2, sin th/2 axis)
        worst['axis'] = max(worst['axis'], abs(math.cos(ax[3] / 2) - q[0]),
                            *(abs(math.sin(ax[3] / 2) * ax[k] - q[k + 1]) for k in range(3)))
    for f in worst:
        check(worst[f] < 1e-13, '%s: --rot %s rebuilds R (40 random q, worst %.2g)' % (robot, f, worst[f]))
    check(ranges, '%s: angles inside their documented ranges, w >= 0' % robot)
    check(textbook < 1e-9, '%s: rpy and zyz equal the textbook atan2 formulas away from the singularity (%.2g)'
          % (robot, textbook))

# ---- singular cases: gimbal lock, b = 0 and pi, angle 0 and pi ----
tmp = tempfile.mkdtemp()

def robot_file(name, body):
    path = os.path.join(tmp, name + '.dh')
    with open(path, 'w') as f:
        f.write('format 1\nrobot %s\nconvention standard\nangles deg\n%s\n' % (name, body))
    return path

lock_up = robot_file('lockup', 'link 0 0 0 q1\ntool t ry 90 rx 30')     # Rz(q1) Ry(90) Rx(30)
lock_down = robot_file('lockdown', 'link 0 0 0 q1\ntool t ry -90')
flip = robot_file('flip', 'link 0 0 0 q1\ntool t rx 180')               # zyz b = pi
planar = 'robots/planar2.dh'
for path, q, want, form, desc in [
        (lock_up, [0.5], [0, math.pi / 2, 0.5 - math.pi / 6], 'rpy', 'pitch +90: roll 0, yaw = q1 - 30 deg'),
        (lock_down, [0.5], [0, -math.pi / 2, 0.5], 'rpy', 'pitch -90: roll 0, yaw = q1'),
        (planar, [0.3, 0.4], [0, 0, 0.7], 'zyz', 'b = 0: a = 0, c = q1 + q2'),
        (flip, [0.3], [0, math.pi, math.pi - 0.3], 'zyz', 'b = 180 deg: a = 0, c = 180 deg - q1'),
        (planar, [0, 0], [1, 0, 0, 0], 'quat', 'identity: quat 1 0 0 0'),
        (planar, [0, 0], [0, 0, 1, 0], 'axis', 'identity: axis 0 0 1, angle 0'),
        (flip, [0], [0, 1, 0, 0], 'quat', 'a half turn about x: quat 0 1 0 0'),
        (flip, [0], [1, 0, 0, math.pi], 'axis', 'a half turn about x: axis 1 0 0, angle pi'),
        (planar, [math.pi / 2, math.pi / 2], [0, 0, 0, 1], 'quat', 'a half turn about z: quat 0 0 0 1'),
        (flip, [math.pi], [0, 0, 1, 0], 'quat', 'Rz(180) Rx(180): quat 0 0 1 0')]:
    rc, out, err = run(['fk', path, '--rot', form, '-f', 'json'] + [repr(x) for x in q])
    got = json.loads(out)[form] if rc == 0 else None
    ok = got is not None and all(abs(math.remainder(u - v, 2 * math.pi) if form in ('rpy', 'zyz') else u - v) < 1e-12
                                 for u, v in zip(got, want))
    check(ok, 'fk --rot %s, %s' % (form, desc), 'want %s got %s %s' % (want, got, err))

# ---- output layouts: plain appends after T, csv names the columns, --deg leaves angles in rad ----
rc, out, _ = run(['fk', 'robots/ur5.dh', 'home', '--rot', 'quat', '--links', '-f', 'plain'])
rc2, t_only, _ = run(['fk', 'robots/ur5.dh', 'home', '-f', 'plain'])
vals = out.split()
js = json.loads(run(['fk', 'robots/ur5.dh', 'home', '--rot', 'quat', '--links', '-f', 'json'])[1])
want = t_only.split() + [repr(x) for x in js['quat']] + [repr(float(x)) for A in js['A'] for row in A for x in row]
check(rc == 0 and len(vals) == 16 + 4 + 6 * 16 and [float(v) for v in vals] == [float(v) for v in want],
      'fk --rot quat --links -f plain: T, then w x y z, then A_1..A_6 row-major', out)
rc, out, _ = run(['fk', 'robots/ur5.dh', 'home', '--rot', 'axis', '--links', '-f', 'csv'])
head = out.splitlines()[0].split(',')
check(head[16:20] == ['axis1', 'axis2', 'axis3', 'axis4'] and head[20] == 'A1_11' and head[-1] == 'A6_44',
      'fk --rot axis --links -f csv: header T11..T44,axis1..axis4,A1_11..A6_44', ','.join(head[14:22]))
d1 = json.loads(run(['fk', 'robots/ur5.dh', '--rot', 'rpy', '-f', 'json', '--deg', '10', '20', '30', '40', '50', '60'])[1])
d2 = json.loads(run(['fk', 'robots/ur5.dh', '--rot', 'rpy', '-f', 'json'] + [repr(math.radians(x)) for x in (10, 20, 30, 40, 50, 60)])[1])
check(max(abs(u - v) for u, v in zip(d1['rpy'], d2['rpy'])) < 1e-14, '--deg: q in degrees, rpy still in radians')

# ---- the A_i: the DH formula from the table, and their product is fk ----
def dh_std(d, a, alpha, theta):
    T = np.eye(4)
    T[:3, :3] = Rz(theta) @ Rx(alpha)
    T[:3, 3] = [a * math.cos(theta), a * math.sin(theta), d]
    return T

def dh_mod(d, a, alpha, theta):
    T = np.eye(4)
    T[:3, :3] = Rx(alpha) @ Rz(theta)
    T[:3, 3] = [a, -math.sin(alpha) * d, math.cos(alpha) * d]
    return T

UR5 = [(0.089159, 0, 90), (0, -0.425, 0), (0, -0.39225, 0), (0.10915, 0, 90), (0.09465, 0, -90), (0.0823, 0, 0)]
qs = rng.uniform(-math.pi, math.pi, size=(20, 6))
recs = records(['fk', 'robots/ur5.dh', '--links', '--all'], qs)
worst_a = worst_p = 0.0
for q, r in zip(qs, recs):
    P = np.eye(4)
    for i, (d, a, al) in enumerate(UR5):
        A = dh_std(d, a, math.radians(al), q[i])
        worst_a = max(worst_a, np.abs(np.array(r['A'][i]) - A).max())
        P = P @ np.array(r['A'][i])
        worst_p = max(worst_p, np.abs(P - np.array(r['frames'][i])).max())
    worst_p = max(worst_p, np.abs(P - np.array(r['T'])).max())
check(worst_a < 1e-15, 'ur5 --links: A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha) of the table (%.2g)' % worst_a)
check(worst_p < 1e-14, 'ur5 --links: A_1 ... A_i = fk --all frame i, A_1 ... A_6 = T (%.2g)' % worst_p)
# panda: modified DH, a tool line: T = A_1 ... A_7 tool; the frames are the products
recs = records(['fk', 'robots/panda.dh', '--links', '--all'], rng.uniform(-1, 1, size=(10, 7)))
worst = 0.0
for r in recs:
    P = np.eye(4)
    for i, A in enumerate(r['A']):
        P = P @ np.array(A)
        worst = max(worst, np.abs(P - np.array(r['frames'][i])).max())
    # the last A is a constant flange link when the file has one: the products still match
check(worst < 1e-14, 'panda (modified): the products of A_i are fk --all frames (%.2g)' % worst)
rc, out, _ = run(['fk', 'robots/panda.dh', 'qz', '--links', '-f', 'json'])
A1 = np.array(json.loads(out)['A'][0])
check(rc == 0 and np.abs(A1[:3, :3] - dh_mod(0.333, 0, 0, 0)[:3, :3]).max() < 1e-15 and abs(A1[2, 3] - 0.333) < 1e-15,
      'panda --links: A_1 = Rx(0) Tx(0) Rz(0) Tz(0.333) at qz', A1)

# ---- the analytic Jacobian: a central difference of (p, angles) over q ----
def pose_vec(robot, form, q):
    rc, out, err = run(['fk', robot, '--rot', form, '-f', 'json'] + [repr(float(x)) for x in q])
    r = json.loads(out)
    return np.concatenate([np.array(r['T'])[:3, 3], r[form]])

for robot, form in [('robots/ur5.dh', 'rpy'), ('robots/ur5.dh', 'zyz'), ('robots/puma560.dh', 'rpy'),
                    ('robots/stanford.dh', 'zyz')]:
    nq = json.loads(run(['info', robot, '-f', 'json'])[1])['n']
    qs = rng.uniform(-2, 2, size=(6, nq))
    recs = records(['jac', robot, '--analytic', form], qs)
    worst = 0.0
    h = 1e-6
    for q, r in zip(qs, recs):
        Ja = np.array(r['Ja'])
        fd = np.zeros((6, nq))
        for j in range(nq):
            e = np.zeros(nq)
            e[j] = h
            dv = pose_vec(robot, form, q + e) - pose_vec(robot, form, q - e)
            dv[3:] = [math.remainder(x, 2 * math.pi) for x in dv[3:]]
            fd[:, j] = dv / (2 * h)
        worst = max(worst, np.abs(Ja - fd).max() / max(1, np.abs(Ja).max()))
        # the linear rows are J's
        worst = max(worst, np.abs(Ja[:3] - np.array(r['J'])[:3]).max())
    check(worst < 1e-7, '%s: jac --analytic %s = central difference of (p, %s) over q (6 random q, %.2g)'
          % (robot, form, form, worst))

q = [0.1, -0.7, 1.1, 0.3, 0.9, -0.4]
a = json.loads(run(['jac', 'robots/ur5.dh', '--analytic', 'rpy', '-f', 'json'] + [repr(x) for x in q])[1])
b = json.loads(run(['jac', 'robots/ur5.dh', '--analytic', 'rpy', '--frame', 'tool', '-f', 'json'] + [repr(x) for x in q])[1])
check(a['Ja'] == b['Ja'] and a['J'] != b['J'], 'jac --analytic --frame tool: J in tool axes, Ja the same as in base axes')
rc, out, err = run(['jac', planar, '--analytic', 'zyz', '0.3', '0.4'])
check(rc == 1 and out == '' and err == 'command line: the analytic Jacobian (zyz) is singular here: sin(b) = 0 (b = 0 or 180 deg)\n',
      'jac --analytic zyz at b = 0: the record fails (exit 1) and says why', '%d %r' % (rc, err))
rc, out, err = run(['jac', lock_up, '--analytic', 'rpy', '--keep-going', '-f', 'plain'], '0.5\n')
check(rc == 1 and out == '' and 'singular here: cos(pitch) = 6.12e-17 (gimbal lock: pitch = +-90 deg)' in err,
      'jac --analytic rpy at gimbal lock: the record fails (exit 1)', '%d %r' % (rc, err))
rc, out, err = run(['jac', planar, '--analytic', 'rpy', '-f', 'plain', '0.3', '0.4'])
vals = [float(x) for x in out.split()]
check(rc == 0 and len(vals) == 24 and vals[12:] == vals[:12],
      'jac --analytic rpy -f plain: J, then Ja (planar2: Ja = J, the yaw rate is wz)', out)

done()
