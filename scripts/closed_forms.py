#!/usr/bin/env python3
"""closed_forms.py - independent closed-form references for dhsolve's tests.

Everything here is derived from first principles and the numbers listed in
robots/README ("The numbers"), never from dhsolve's code or its robot files:

  kinematics  planar arms (planar2, planar2-remote, fivebar, fivebar-decoupled) and the
              Cartesian arm ppp: the tool pose written by hand from the geometry (absolute
              link angles, link vectors), then checked against a symbolic product of the
              DH matrices of the table (a second derivation).  ur5, ur5-seed, arm6: the
              symbolic product of the table's DH matrices and the geometric Jacobian
              z_{i-1} x (p - o_{i-1}), z_{i-1}.
  det J       ur5: det J = a2 a3 s3 s5 (a2 c2 + a3 c23 + d5 s234), proven symbolically (with
              symbolic lengths) as a polynomial identity in c_i, s_i modulo c_i^2 + s_i^2 = 1.
              arm6: derived the same way and factored: det J = l2 l3 s3 s5 (l2 c2 + l3 c23)
              (a spherical wrist at o3; the sign comes from theta5 = -q5).
  dynamics    planar arms and ppp: the kinetic energy T = 1/2 sum m_i |v_ci|^2 + 1/2 Izz_i w_i^2
              written with the com positions p_ci(q) by hand; D = d^2 T / dqd^2 (the
              Lagrangian); c_ijk = 1/2 (dd_kj/dq_i + dd_ki/dq_j - dd_ij/dq_k) (Spong: i, j the
              velocity indices, k the equation), C_kj = sum_i c_ijk qd_i, V = -sum m_i g . p_ci,
              phi = dV/dq, tau = D qdd + C qd + phi; tau is checked against the Euler-Lagrange
              equations d/dt dL/dqd - dL/dq taken directly (a second derivation).
  ur5-seed    the change of variables q' = (q1 - pi, q2 - pi/2, q3, pi/2 - q4, q5, q6 - pi)
              with B = E = I: T_seed(q') = B T_ur5(q) E, proven symbolically.

Run it (`.venv/bin/python scripts/closed_forms.py`) to print every derivation and check.
Indices in the API are 0-based; the docstrings name Spong's 1-based symbols where they help.
"""
import functools
import math

import numpy as np
import sympy as sp

R = sp.Rational
PI = sp.pi
DEG = sp.pi / 180


def num(s):
    """an exact rational from a decimal string of the robot table"""
    return sp.Rational(str(s))


# ---------------------------------------------------------------------------------------
# symbolic helpers

def rz(t):
    c, s = sp.cos(t), sp.sin(t)
    return sp.Matrix([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def dh_std(d, a, alpha, theta):
    """standard DH: A = Rz(theta) Tz(d) Tx(a) Rx(alpha)"""
    ct, st, ca, sa = sp.cos(theta), sp.sin(theta), sp.cos(alpha), sp.sin(alpha)
    return sp.Matrix([[ct, -st * ca, st * sa, a * ct],
                      [st, ct * ca, -ct * sa, a * st],
                      [0, sa, ca, d],
                      [0, 0, 0, 1]])


def dh_poly(d, a, ca, sa, ct, st):
    """standard DH with cos/sin of theta and alpha given as symbols or numbers"""
    return sp.Matrix([[ct, -st * ca, st * sa, a * ct],
                      [st, ct * ca, -ct * sa, a * st],
                      [0, sa, ca, d],
                      [0, 0, 0, 1]])


def frame_inv(T):
    Rt = T[:3, :3].T
    return sp.Matrix.vstack(sp.Matrix.hstack(Rt, -Rt * T[:3, 3]), sp.Matrix([[0, 0, 0, 1]]))


def qsyms(n):
    return sp.symbols('q1:%d' % (n + 1), real=True)


def qdsyms(n):
    return sp.symbols('qd1:%d' % (n + 1), real=True)


def qddsyms(n):
    return sp.symbols('qdd1:%d' % (n + 1), real=True)


# ---------------------------------------------------------------------------------------
# DH tables of robots/README's "The numbers" (standard DH), rows (d, a, alpha, theta); q = qsyms(6)

def table_ur5(q):
    d = [num('0.089159'), 0, 0, num('0.10915'), num('0.09465'), num('0.0823')]
    a = [0, num('-0.425'), num('-0.39225'), 0, 0, 0]
    al = [90 * DEG, 0, 0, 90 * DEG, -90 * DEG, 0]
    return [(d[i], a[i], al[i], q[i]) for i in range(6)]


def table_ur5_seed(q):
    d = [num('0.089159'), num('0.13585'), num('-0.1197'), num('-0.093'), num('0.09465'),
         num('0.0823')]
    a = [0, num('0.425'), num('0.39225'), 0, 0, 0]
    al = [90 * DEG, 0, 180 * DEG, 90 * DEG, 90 * DEG, 0]
    th = [180 * DEG + q[0], -90 * DEG + q[1], q[2], -90 * DEG + q[3], q[4], q[5]]
    return [(d[i], a[i], al[i], th[i]) for i in range(6)]


ARM6 = dict(l1=num('0.45'), l2=num('0.7'), l3=num('0.6'), L=num('0.12'))


def table_arm6(q):
    p = ARM6
    d = [p['l1'], 0, 0, 0, 0, p['L']]
    a = [0, p['l2'], p['l3'], 0, 0, 0]
    al = [-90 * DEG, 0, 0, 90 * DEG, 90 * DEG, 0]
    th = [q[0], q[1], q[2], q[3], -q[4], q[5]]
    return [(d[i], a[i], al[i], th[i]) for i in range(6)]


PPP = dict(l1=num('0.5'), l2=num('0.4'), l3=num('0.3'))


def table_ppp(q):
    p = PPP
    return [(p['l1'] + q[0], 0, 90 * DEG, 0),
            (p['l2'] + q[1], 0, -90 * DEG, 90 * DEG),
            (p['l3'] + q[2], 0, 0, 0)]


def dh_frames(table):
    """T_0^i for i = 0..n (T_0^0 = I) by the product of the standard DH matrices"""
    T = sp.eye(4)
    out = [T]
    for row in table:
        T = T * dh_std(*row)
        out.append(T)
    return out


def geometric_jacobian(table, q):
    """6 x n geometric Jacobian of the tool origin, base axes, w.r.t. q by the chain rule:
    a link whose theta (d) is an affine function of q contributes coef * [z x (p - o); z]
    (coef * [z; 0]) to every q it contains"""
    frames = dh_frames(table)
    p = frames[-1][:3, 3]
    n = len(q)
    J = sp.zeros(6, n)
    for i, (d, a, al, th) in enumerate(table):
        z = frames[i][:3, 2]
        o = frames[i][:3, 3]
        for k in range(n):
            ct = sp.diff(th, q[k])
            cd = sp.diff(d, q[k])
            if ct != 0:
                J[:3, k] += ct * z.cross(p - o)
                J[3:, k] += ct * z
            if cd != 0:
                J[:3, k] += cd * z
    return J


# ---------------------------------------------------------------------------------------
# planar arms and ppp by hand: link angles, link vectors, com positions

def e(phi):
    return sp.Matrix([sp.cos(phi), sp.sin(phi), 0])


def eperp(phi):
    return sp.Matrix([-sp.sin(phi), sp.cos(phi), 0])


def planar_T(phi, p):
    """pose with rotation Rz(phi) and origin p"""
    T = rz(phi)
    T[:3, 3] = p
    return T


class Planar:
    """a planar robot written by hand.  links: list of dicts with
       phi  absolute angle of link frame i (rotation Rz(phi) relative to the base)
       o    origin of link frame i (base coordinates)
       m, cx, cy, izz  mass, com in link frame i (x, y), Izz about the com
    tool: index of the link carrying the tool; grav: gravity vector (3)"""

    def __init__(self, name, n, links, tool, grav, params, table=None, task=(0, 1)):
        self.name, self.n, self.links, self.tool = name, n, links, tool
        self.grav, self.params, self.table, self.task = grav, params, table, task


def make_planar2(remote=False, symbolic=False):
    """planar2 (relative angles) and planar2-remote (absolute angles, theta2 = q2 - q1)"""
    q = qsyms(2)
    if symbolic:
        l1, l2, m1, m2, I1, I2, c1, c2 = sp.symbols('l1 l2 m1 m2 I1 I2 cx1 cx2', real=True)
        g = sp.Symbol('g0', positive=True)
    else:
        l1, l2, m1, m2, I1, I2 = num(1), num('0.8'), num(2), num('1.5'), num('0.1'), num('0.05')
        c1, c2 = -l1 / 2, -l2 / 2
        g = num('9.81')
    # absolute angles of the links: link 1 turns by q1; link 2 by q1 + q2 (relative) or q2
    # (remote: q2 is measured from the x0 axis, theta2 = q2 - q1)
    phi1 = q[0]
    phi2 = q[1] if remote else q[0] + q[1]
    o1 = l1 * e(phi1)
    o2 = o1 + l2 * e(phi2)
    links = [dict(phi=phi1, o=o1, m=m1, cx=c1, cy=0, izz=I1),
             dict(phi=phi2, o=o2, m=m2, cx=c2, cy=0, izz=I2)]
    table = [(0, l1, 0, q[0]), (0, l2, 0, (q[1] - q[0]) if remote else q[1])]
    params = dict(l1=l1, l2=l2, m1=m1, m2=m2, I1=I1, I2=I2, cx1=c1, cx2=c2, g=g)
    return Planar('planar2-remote' if remote else 'planar2', 2, links, 1,
                  sp.Matrix([0, -g, 0]), params, table)


def make_fivebar(decoupled=False, symbolic=False):
    """Spong's five-bar: chain A = link 1 (theta q1, length l1) then link 4
    (theta q2 - q1 + pi, length l4); chain B = link 2 (theta q2, l2) then link 3
    (theta q1 - q2, l3).  Links keep Spong's numbers here (1, 2, 3, 4)."""
    q = qsyms(2)
    if symbolic:
        l1, l2, l3, l4 = sp.symbols('l1 l2 l3 l4', real=True)
        m1, m2, m3, m4 = sp.symbols('m1 m2 m3 m4', real=True)
        lc1, lc2, lc3, lc4 = sp.symbols('lc1 lc2 lc3 lc4', real=True)
        I1, I2, I3, I4 = sp.symbols('I1 I2 I3 I4', real=True)
        g = sp.Symbol('g0', positive=True)
    else:
        l1, l2, l3, l4 = num(1), num('0.3'), num(1), num('0.9')
        m1, m2, m3, m4 = num(2), num('0.5'), num('0.8'), num('1.2')
        lc1, lc2, lc3, lc4 = num('0.5'), num('0.15'), num('0.5'), num('0.45')
        I1, I2, I3, I4 = num('0.17'), num('0.004'), num('0.07'), num('0.08')
        if decoupled:
            m3, lc3 = num(2), num('0.6')    # c3 = (-0.4, 0, 0)
            m4, lc4 = num('0.9'), num('0.4')  # c4 = (-0.5, 0, 0)
        g = num('9.81')
    # absolute angles: link 1 q1; link 4 q1 + (q2 - q1 + pi) = q2 + pi; link 2 q2;
    # link 3 q2 + (q1 - q2) = q1.  Coms at lc from the joint: cx = lc - a in frame i.
    phi1, phi4, phi2, phi3 = q[0], q[1] + PI, q[1], q[0]
    o1 = l1 * e(phi1)
    o4 = o1 + l4 * e(phi4)          # = l1 e(q1) - l4 e(q2): the tool
    o2 = l2 * e(phi2)
    o3 = o2 + l3 * e(phi3)
    links = [dict(phi=phi1, o=o1, m=m1, cx=lc1 - l1, cy=0, izz=I1, spong=1),
             dict(phi=phi4, o=o4, m=m4, cx=lc4 - l4, cy=0, izz=I4, spong=4),
             dict(phi=phi2, o=o2, m=m2, cx=lc2 - l2, cy=0, izz=I2, spong=2),
             dict(phi=phi3, o=o3, m=m3, cx=lc3 - l3, cy=0, izz=I3, spong=3)]
    params = dict(l1=l1, l2=l2, l3=l3, l4=l4, m1=m1, m2=m2, m3=m3, m4=m4,
                  lc1=lc1, lc2=lc2, lc3=lc3, lc4=lc4, I1=I1, I2=I2, I3=I3, I4=I4, g=g)
    tableA = [(0, l1, 0, q[0]), (0, l4, 0, q[1] - q[0] + PI)]
    return Planar('fivebar-decoupled' if decoupled else 'fivebar', 2, links, 1,
                  sp.Matrix([0, -g, 0]), params, tableA)


def com_position(link):
    """p_c = o + Rz(phi) (cx, cy, 0)"""
    return link['o'] + link['cx'] * e(link['phi']) + link['cy'] * eperp(link['phi'])


# ---------------------------------------------------------------------------------------
# Lagrangian dynamics from com positions

class Lagrangian:
    """bodies: list of (m, p_c(q) 3-vector, omega_z(q, qd) scalar or 0, Izz)"""

    def __init__(self, q, bodies, grav):
        n = len(q)
        self.q, self.n = q, n
        self.qd, self.qdd = qdsyms(n), qddsyms(n)
        qd = sp.Matrix(self.qd)
        KE = 0
        V = 0
        for m, pc, wz, izz in bodies:
            v = pc.jacobian(q) * qd
            KE += R(1, 2) * m * (v.T * v)[0, 0] + R(1, 2) * izz * wz ** 2
            V += -m * (grav.T * pc)[0, 0]
        self.KE, self.V = sp.expand(KE), V
        # D from the Lagrangian: T = 1/2 qd^T D qd
        self.D = sp.Matrix(n, n, lambda i, j: sp.trigsimp(sp.diff(self.KE, self.qd[i], self.qd[j])))
        D = self.D
        self.c = [[[sp.trigsimp(R(1, 2) * (sp.diff(D[k, j], q[i]) + sp.diff(D[k, i], q[j])
                                          - sp.diff(D[i, j], q[k])))
                    for k in range(n)] for j in range(n)] for i in range(n)]
        self.C = sp.Matrix(n, n, lambda k, j: sum(self.c[i][j][k] * self.qd[i] for i in range(n)))
        self.phi = sp.Matrix([sp.simplify(sp.diff(V, q[k])) for k in range(n)])
        self.tau = D * sp.Matrix(self.qdd) + self.C * qd + self.phi

    def euler_lagrange(self):
        """tau_k = d/dt dL/dqd_k - dL/dq_k computed directly (second derivation)"""
        t = sp.Symbol('t')
        n = self.n
        f = [sp.Function('f%d' % k)(t) for k in range(n)]
        to_t = {self.q[k]: f[k] for k in range(n)}
        to_t.update({self.qd[k]: sp.diff(f[k], t) for k in range(n)})
        L = (self.KE - self.V).subs(to_t, simultaneous=True)
        back = {}
        for k in range(n):
            back[sp.diff(f[k], t, 2)] = self.qdd[k]
        out = []
        for k in range(n):
            dq = sp.diff(f[k], t)
            e_k = sp.diff(sp.diff(L, dq), t) - sp.diff(L, f[k])
            e_k = e_k.subs(back)
            e_k = e_k.subs({sp.diff(f[j], t): self.qd[j] for j in range(n)})
            e_k = e_k.subs({f[j]: self.q[j] for j in range(n)})
            out.append(e_k)
        return sp.Matrix(out)


def planar_lagrangian(P):
    q = qsyms(P.n)
    qd = qdsyms(P.n)
    bodies = []
    for L in P.links:
        wz = sum(sp.diff(L['phi'], q[k]) * qd[k] for k in range(P.n))
        bodies.append((L['m'], com_position(L), wz, L['izz']))
    return Lagrangian(q, bodies, P.grav)


def ppp_lagrangian():
    """ppp: no link rotates (every joint prismatic) and I = 0; the coms (c = 0) are the
    link origins o1 = (0, 0, l1+q1), o2 = (0, -(l2+q2), l1+q1), o3 = (-(l3+q3), -(l2+q2), l1+q1)"""
    q = qsyms(3)
    p = PPP
    o1 = sp.Matrix([0, 0, p['l1'] + q[0]])
    o2 = sp.Matrix([0, -(p['l2'] + q[1]), p['l1'] + q[0]])
    o3 = sp.Matrix([-(p['l3'] + q[2]), -(p['l2'] + q[1]), p['l1'] + q[0]])
    bodies = [(num(3), o1, 0, 0), (num(2), o2, 0, 0), (num(1), o3, 0, 0)]
    return Lagrangian(q, bodies, sp.Matrix([0, 0, -num('9.81')]))


def ppp_T_hand():
    q = qsyms(3)
    p = PPP
    return sp.Matrix([[0, 0, -1, -(p['l3'] + q[2])],
                      [0, 1, 0, -(p['l2'] + q[1])],
                      [1, 0, 0, p['l1'] + q[0]],
                      [0, 0, 0, 1]])


def ppp_J_hand():
    J = sp.zeros(6, 3)
    J[2, 0] = 1      # d z / d q1
    J[1, 1] = -1     # d y / d q2
    J[0, 2] = -1     # d x / d q3
    return J


def planar_T_hand(P):
    L = P.links[P.tool]
    return planar_T(L['phi'], L['o'])


def planar_J_hand(P):
    """6 x n: rows vx, vy = d(x, y)/dq; vz = 0; wx = wy = 0; wz = d phi_tool / dq"""
    q = qsyms(P.n)
    L = P.links[P.tool]
    J = sp.zeros(6, P.n)
    J[0:3, :] = L['o'].jacobian(q)
    for k in range(P.n):
        J[5, k] = sp.diff(L['phi'], q[k])
    return J


# ---------------------------------------------------------------------------------------
# numeric evaluation (lambdify), cached per robot

PLANAR_NAMES = ('planar2', 'planar2-remote', 'fivebar', 'fivebar-decoupled')
SPATIAL_NAMES = ('ur5', 'ur5-seed', 'arm6')
DYN_NAMES = PLANAR_NAMES + ('ppp',)
NQ = {'planar2': 2, 'planar2-remote': 2, 'fivebar': 2, 'fivebar-decoupled': 2, 'ppp': 3,
      'ur5': 6, 'ur5-seed': 6, 'arm6': 6}
PRISMATIC = {'ppp'}


def planar_model(name, symbolic=False):
    if name == 'planar2':
        return make_planar2(False, symbolic)
    if name == 'planar2-remote':
        return make_planar2(True, symbolic)
    if name == 'fivebar':
        return make_fivebar(False, symbolic)
    if name == 'fivebar-decoupled':
        return make_fivebar(True, symbolic)
    raise KeyError(name)


SPATIAL_TABLES = {'ur5': table_ur5, 'ur5-seed': table_ur5_seed, 'arm6': table_arm6}


@functools.lru_cache(maxsize=None)
def _kin(name):
    """(T(q), J(q)) as lambdified functions of the n joint values"""
    n = NQ[name]
    q = qsyms(n)
    if name in PLANAR_NAMES:
        P = planar_model(name)
        T, J = planar_T_hand(P), planar_J_hand(P)
    elif name == 'ppp':
        T, J = ppp_T_hand(), ppp_J_hand()
    else:
        table = SPATIAL_TABLES[name](q)
        T = dh_frames(table)[-1]
        J = geometric_jacobian(table, q)
    fT = sp.lambdify(q, T, 'numpy', cse=True)
    fJ = sp.lambdify(q, J, 'numpy', cse=True)
    return fT, fJ


def fk(name, q):
    """4 x 4 tool pose at q"""
    return np.array(_kin(name)[0](*[float(x) for x in q]), dtype=float)


def jac(name, q):
    """6 x n geometric Jacobian of the tool origin in base axes"""
    return np.array(_kin(name)[1](*[float(x) for x in q]), dtype=float)


def task_rows(name):
    """the rows of J that count for rank (planar arms: x, y)"""
    return [0, 1] if name in PLANAR_NAMES else list(range(6))


@functools.lru_cache(maxsize=None)
def lagrangian(name):
    if name == 'ppp':
        return ppp_lagrangian()
    return planar_lagrangian(planar_model(name))


@functools.lru_cache(maxsize=None)
def _dyn(name):
    L = lagrangian(name)
    args = list(L.q) + list(L.qd) + list(L.qdd)
    c = sp.Array(L.c)
    return (sp.lambdify(args, L.D, 'numpy'), sp.lambdify(args, L.C, 'numpy'),
            sp.lambdify(args, L.phi, 'numpy'), sp.lambdify(args, c, 'numpy'),
            sp.lambdify(args, L.tau, 'numpy'))


def _args(name, q, qd=None, qdd=None):
    n = NQ[name]
    z = [0.0] * n
    return [float(x) for x in q] + [float(x) for x in (qd if qd is not None else z)] + \
           [float(x) for x in (qdd if qdd is not None else z)]


def _arr(x, shape):
    return np.broadcast_to(np.array(x, dtype=float), shape).copy()


def mass(name, q):
    n = NQ[name]
    return _arr(_dyn(name)[0](*_args(name, q)), (n, n))


def coriolis(name, q, qd):
    n = NQ[name]
    return _arr(_dyn(name)[1](*_args(name, q, qd)), (n, n))


def gravity(name, q):
    n = NQ[name]
    return _arr(_dyn(name)[2](*_args(name, q)), (n, 1)).reshape(n)


def christoffel(name, q):
    """c[i][j][k] = c_ijk (0-based; Spong's c_{i+1,j+1,k+1})"""
    n = NQ[name]
    return _arr(_dyn(name)[3](*_args(name, q)), (n, n, n))


def inverse(name, q, qd, qdd):
    n = NQ[name]
    return _arr(_dyn(name)[4](*_args(name, q, qd, qdd)), (n, 1)).reshape(n)


def forward(name, q, qd, tau):
    """qdd = D^-1 (tau - C qd - phi)"""
    D = mass(name, q)
    rhs = np.asarray(tau, float) - coriolis(name, q, qd) @ np.asarray(qd, float) - gravity(name, q)
    return np.linalg.solve(D, rhs)


# ---------------------------------------------------------------------------------------
# determinants and singular families

UR5 = dict(a2=-0.425, a3=-0.39225, d5=0.09465)


def ur5_detj(q):
    """det J = a2 a3 s3 s5 (a2 c2 + a3 c23 + d5 s234)  (proven by prove_ur5_detj)"""
    a2, a3, d5 = UR5['a2'], UR5['a3'], UR5['d5']
    q2, q3, q4, q5 = q[1], q[2], q[3], q[4]
    return a2 * a3 * math.sin(q3) * math.sin(q5) * (
        a2 * math.cos(q2) + a3 * math.cos(q2 + q3) + d5 * math.sin(q2 + q3 + q4))


def arm6_detj(q):
    """det J = l2 l3 s3 s5 (l2 c2 + l3 c23)  (derived by derive_arm6_detj)"""
    l2, l3 = float(ARM6['l2']), float(ARM6['l3'])
    q2, q3, q5 = q[1], q[2], q[4]
    return l2 * l3 * math.sin(q3) * math.sin(q5) * (l2 * math.cos(q2) + l3 * math.cos(q2 + q3))


def planar_detj(name, q):
    """det of the 2 x 2 task (x, y) Jacobian"""
    if name == 'planar2':
        return 1.0 * 0.8 * math.sin(q[1])
    if name == 'planar2-remote':
        return 1.0 * 0.8 * math.sin(q[1] - q[0])
    if name in ('fivebar', 'fivebar-decoupled'):
        return 1.0 * 0.9 * math.sin(q[0] - q[1])
    raise KeyError(name)


SHOULDER_TEXT = {'ur5': 'a2 c2 + a3 c23 + d5 s234', 'arm6': 'l2 c2 + l3 c23'}


def shoulder_factor(name, q):
    """the factor of det J that vanishes at the shoulder singularity"""
    if name == 'ur5':
        a2, a3, d5 = UR5['a2'], UR5['a3'], UR5['d5']
        return a2 * math.cos(q[1]) + a3 * math.cos(q[1] + q[2]) + d5 * math.sin(q[1] + q[2] + q[3])
    l2, l3 = float(ARM6['l2']), float(ARM6['l3'])
    return l2 * math.cos(q[1]) + l3 * math.cos(q[1] + q[2])


def shoulder_q2(name, q):
    """a q2 on the shoulder family (the other solution is q2 + pi), from q3 (and q4):
    ur5:  c2 (a2 + a3 c3 + d5 s34) + s2 (d5 c34 - a3 s3) = 0
    arm6: c2 (l2 + l3 c3) - s2 l3 s3 = 0"""
    if name == 'ur5':
        a2, a3, d5 = UR5['a2'], UR5['a3'], UR5['d5']
        A = a2 + a3 * math.cos(q[2]) + d5 * math.sin(q[2] + q[3])
        B = d5 * math.cos(q[2] + q[3]) - a3 * math.sin(q[2])
        return math.atan2(-A, B)
    l2, l3 = float(ARM6['l2']), float(ARM6['l3'])
    return math.atan2(l2 + l3 * math.cos(q[2]), l3 * math.sin(q[2]))


# ur5-seed: q' = UR5_SEED_SIGN * q + UR5_SEED_OFFSET, T_seed(q') = B T_ur5(q) E
UR5_SEED_SIGN = (1, 1, 1, -1, 1, 1)
UR5_SEED_OFFSET = (-math.pi, -math.pi / 2, 0.0, math.pi / 2, 0.0, -math.pi)
UR5_SEED_B = np.eye(4)
UR5_SEED_E = np.eye(4)


def ur5_seed_from_ur5(q):
    return [s * x + o for s, x, o in zip(UR5_SEED_SIGN, q, UR5_SEED_OFFSET)]


# ---------------------------------------------------------------------------------------
# symbolic proofs and the stated facts; each returns (ok, description)

def _is_zero(x):
    return sp.simplify(sp.expand_trig(sp.expand(x))) == 0


def _poly_jacobian_in_frame(D, A, CA, SA, coef, K, ref_frame):
    """polynomial Jacobian (in c_i, s_i of the theta_i) expressed in frame K's axes, with
    reference point the origin of frame ref_frame; coef[i] = d theta_i / d q_i (+-1).
    Neither the axes nor the reference point change det J (rotations have det 1, the point
    shift is unimodular block-triangular); a reference point on the last joint's axis is the
    tool point up to such a shift."""
    c = sp.symbols('c1:7', real=True)
    s = sp.symbols('s1:7', real=True)
    As = [dh_poly(D[i], A[i], CA[i], SA[i], c[i], s[i]) for i in range(6)]
    F = {K: sp.eye(4)}
    for i in range(K - 1, -1, -1):
        F[i] = (F[i + 1] * frame_inv(As[i])).expand()
    for i in range(K + 1, 7):
        F[i] = (F[i - 1] * As[i - 1]).expand()
    p = F[ref_frame][:3, 3]
    cols = []
    for i in range(6):
        z, o = F[i][:3, 2], F[i][:3, 3]
        cols.append(coef[i] * sp.Matrix.vstack(z.cross(p - o).expand(), z))
    return sp.Matrix.hstack(*cols), c, s


def _circle_reduce(P, c, s):
    """normal form of a polynomial modulo c_i^2 + s_i^2 - 1 (a Groebner basis: the leading
    terms s_i^2 are coprime)"""
    G = [s[k] ** 2 + c[k] ** 2 - 1 for k in range(len(c))]
    return sp.reduced(sp.expand(P), G, *s, *c)[1]


def prove_ur5_detj():
    """symbolic, lengths as symbols: det J(q) of the UR5 DH table (alpha = 90, 0, 0, 90, -90, 0)
    equals a2 a3 s3 s5 (a2 c2 + a3 c23 + d5 s234) identically"""
    a2, a3, d1, d4, d5, d6 = sp.symbols('a2 a3 d1 d4 d5 d6', real=True)
    D = [d1, 0, 0, d4, d5, d6]
    A = [0, a2, a3, 0, 0, 0]
    CA, SA = [0, 1, 1, 0, 0, 1], [1, 0, 0, 1, -1, 0]
    J, c, s = _poly_jacobian_in_frame(D, A, CA, SA, [1] * 6, 3, 5)
    det = sp.expand(J.det(method='berkowitz'))
    c23 = c[1] * c[2] - s[1] * s[2]
    s23 = s[1] * c[2] + c[1] * s[2]
    s234 = s23 * c[3] + c23 * s[3]
    claim = a2 * a3 * s[2] * s[4] * (a2 * c[1] + a3 * c23 + d5 * s234)
    r = _circle_reduce(det - claim, c, s)
    return r == 0, 'ur5: det J = a2 a3 s3 s5 (a2 c2 + a3 c23 + d5 s234) symbolically ' \
                   '(symbolic a2 a3 d1 d4 d5 d6, modulo c^2 + s^2 = 1)'


def derive_arm6_detj():
    """arm6: det J derived symbolically (lengths as symbols) and compared with the factored
    form l2 l3 s3 s5 (l2 c2 + l3 c23); theta5 = -q5 (coef -1, s5 of theta5 = -s5 of q5)"""
    l1, l2, l3, L = sp.symbols('l1 l2 l3 L', real=True)
    D = [l1, 0, 0, 0, 0, L]
    A = [0, l2, l3, 0, 0, 0]
    CA, SA = [0, 1, 1, 0, 0, 1], [-1, 0, 0, 1, 1, 0]
    J, c, s = _poly_jacobian_in_frame(D, A, CA, SA, [1, 1, 1, 1, -1, 1], 3, 5)
    det = sp.expand(J.det(method='berkowitz'))
    fac = sp.factor(det)
    # in terms of theta5: s(theta5) = s[4]; with q5 = -theta5, sin q5 = -s[4]
    c23 = c[1] * c[2] - s[1] * s[2]
    claim_theta = -l2 * l3 * s[2] * s[4] * (l2 * c[1] + l3 * c23)  # = +l2 l3 s3 sin(q5) (...)
    r = _circle_reduce(det - claim_theta, c, s)
    return r == 0, 'arm6: det J = -l2 l3 s3 sin(theta5) (l2 c2 + l3 c23) = ' \
                   'l2 l3 s3 s5 (l2 c2 + l3 c23) symbolically (factor: %s)' % fac


def prove_ur5_seed():
    """T_seed(q') == T_ur5(q) with q' = (q1 - pi, q2 - pi/2, q3, pi/2 - q4, q5, q6 - pi)"""
    q = qsyms(6)
    qs = [q[0] - PI, q[1] - PI / 2, q[2], PI / 2 - q[3], q[4], q[5] - PI]
    Ts = dh_frames(table_ur5_seed(qs))[-1]
    Tu = dh_frames(table_ur5(q))[-1]
    diff = (Ts - Tu).applyfunc(lambda x: sp.simplify(sp.expand_trig(x)))
    return diff == sp.zeros(4, 4), \
        "ur5-seed: T_seed(q1-pi, q2-pi/2, q3, pi/2-q4, q5, q6-pi) = T_ur5(q) symbolically " \
        "(B = E = I: same base and tool frames; joint 4 reversed)"


def check_kinematics_second_derivation():
    """hand-written planar/ppp tool poses and Jacobians vs the product of the DH matrices
    of the table and its geometric Jacobian"""
    out = []
    for name in PLANAR_NAMES:
        P = planar_model(name)
        q = qsyms(2)
        Tdh = dh_frames(P.table)[-1]
        Jdh = geometric_jacobian(P.table, q)
        okT = all(_is_zero(x) for x in (Tdh - planar_T_hand(P)))
        okJ = all(_is_zero(x) for x in (Jdh - planar_J_hand(P)))
        out.append((okT and okJ, '%s: hand-written T and J equal the DH product of the table'
                    % name))
    q = qsyms(3)
    table = table_ppp(q)
    okT = all(_is_zero(x) for x in (dh_frames(table)[-1] - ppp_T_hand()))
    okJ = all(_is_zero(x) for x in (geometric_jacobian(table, q) - ppp_J_hand()))
    out.append((okT and okJ, 'ppp: hand-written T and J equal the DH product of the table '
                '(T = [[0,0,-1,-(l3+q3)],[0,1,0,-(l2+q2)],[1,0,0,l1+q1]])'))
    return out


def check_euler_lagrange():
    out = []
    for name in DYN_NAMES:
        L = lagrangian(name)
        d = L.euler_lagrange() - L.tau
        ok = all(_is_zero(x) for x in d)
        out.append((ok, '%s: D qdd + C qd + phi equals the Euler-Lagrange equations' % name))
    return out


def check_stated_facts():
    out = []
    q = qsyms(2)
    # planar2 with symbolic parameters: Spong's textbook two-link D (second derivation)
    P = make_planar2(False, symbolic=True)
    L = planar_lagrangian(P)
    p = P.params
    l1, l2, m1, m2, I1, I2 = (p[k] for k in ('l1', 'l2', 'm1', 'm2', 'I1', 'I2'))
    lc1, lc2 = l1 + p['cx1'], l2 + p['cx2']
    Dref = sp.Matrix([[m1 * lc1 ** 2 + m2 * (l1 ** 2 + lc2 ** 2 + 2 * l1 * lc2 * sp.cos(q[1])) + I1 + I2,
                       m2 * (lc2 ** 2 + l1 * lc2 * sp.cos(q[1])) + I2],
                      [0, m2 * lc2 ** 2 + I2]])
    Dref[1, 0] = Dref[0, 1]
    out.append((all(_is_zero(x) for x in (L.D - Dref)),
                "planar2: D is Spong's two-link D (symbolic m, l, lc, I)"))
    # planar2-remote: d12 and the Christoffel symbols, symbolic parameters, com at l2/2
    P = make_planar2(True, symbolic=True)
    L = planar_lagrangian(P)
    p = P.params
    l1, l2, m2 = p['l1'], p['l2'], p['m2']
    sub = {p['cx1']: -p['l1'] / 2, p['cx2']: -p['l2'] / 2}
    D = L.D.subs(sub)
    ok = _is_zero(D[0, 1] - m2 * l1 * l2 / 2 * sp.cos(q[1] - q[0])) and _is_zero(D[1, 0] - D[0, 1])
    out.append((ok, 'planar2-remote: d12 = d21 = m2 l1 (l2/2) cos(q2 - q1)'))
    ok = True
    k = m2 * l1 * l2 / 2 * sp.sin(q[1] - q[0])
    for i in range(2):
        for j in range(2):
            for kk in range(2):
                v = L.c[i][j][kk].subs(sub)
                want = k if (i, j, kk) == (0, 0, 1) else (-k if (i, j, kk) == (1, 1, 0) else 0)
                ok = ok and _is_zero(v - want)
    out.append((ok, 'planar2-remote: only c112 = -c221 = (m2 l1 l2/2) sin(q2 - q1) are non-zero'))
    # fivebar: d12 symbolic
    P = make_fivebar(False, symbolic=True)
    L = planar_lagrangian(P)
    p = P.params
    want = (p['m3'] * p['l2'] * p['lc3'] - p['m4'] * p['l1'] * p['lc4']) * sp.cos(q[0] - q[1])
    out.append((_is_zero(L.D[0, 1] - want) and _is_zero(L.D[1, 0] - want),
                'fivebar: d12 = (m3 l2 lc3 - m4 l1 lc4) cos(q1 - q2) (symbolic parameters)'))
    d11 = p['m1'] * p['lc1'] ** 2 + p['m3'] * p['lc3'] ** 2 + p['m4'] * p['l1'] ** 2 + p['I1'] + p['I3']
    d22 = p['m2'] * p['lc2'] ** 2 + p['m3'] * p['l2'] ** 2 + p['m4'] * p['lc4'] ** 2 + p['I2'] + p['I4']
    out.append((_is_zero(L.D[0, 0] - d11) and _is_zero(L.D[1, 1] - d22),
                "fivebar: d11, d22 are Spong's constants"))
    # fivebar-decoupled with the numbers
    L = lagrangian('fivebar-decoupled')
    const = all(sp.simplify(x).free_symbols == set() for x in L.D)
    diag = L.D[0, 1] == 0 and L.D[1, 0] == 0
    allc = all(L.c[i][j][k] == 0 for i in range(2) for j in range(2) for k in range(2))
    out.append((const and diag and allc,
                'fivebar-decoupled: D diagonal and constant (%s, %s), every c_ijk = 0'
                % (L.D[0, 0], L.D[1, 1])))
    # ppp
    L = lagrangian('ppp')
    const = all(x.free_symbols == set() for x in L.D)
    diag = all(L.D[i, j] == 0 for i in range(3) for j in range(3) if i != j)
    phic = all(x.free_symbols == set() for x in L.phi)
    out.append((const and diag and phic and list(L.D.diagonal()) == [6, 3, 1],
                'ppp: D = diag(6, 3, 1) constant, phi = %s constant' % list(L.phi)))
    return out


def all_checks():
    out = []
    out += check_kinematics_second_derivation()
    out.append(prove_ur5_detj())
    out.append(derive_arm6_detj())
    out.append(prove_ur5_seed())
    out += check_stated_facts()
    out += check_euler_lagrange()
    return out


def main():
    for name in DYN_NAMES:
        L = lagrangian(name)
        print('== %s' % name)
        print('D =', L.D.tolist())
        print('phi =', L.phi.T.tolist()[0])
        nz = [('c%d%d%d' % (i + 1, j + 1, k + 1), L.c[i][j][k])
              for i in range(L.n) for j in range(L.n) for k in range(L.n) if L.c[i][j][k] != 0]
        print('non-zero Christoffel symbols (Spong, 1-based):', nz)
    print('== kinematics')
    for name in PLANAR_NAMES:
        P = planar_model(name)
        print(name, 'T =', planar_T_hand(P).tolist())
    fails = 0
    for ok, desc in all_checks():
        print('%s - %s' % ('ok' if ok else 'FAILED', desc))
        fails += not ok
    return 1 if fails else 0


if __name__ == '__main__':
    raise SystemExit(main())
