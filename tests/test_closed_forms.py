#!/usr/bin/env python3
"""test_closed_forms.py - dhsolve against independent closed forms (scripts/closed_forms.py).

Runs ./dhsolve (or $DHSOLVE) with --format json, records on stdin, one process per robot per
verb, at fixed-seed random configurations, and prints one TAP line per assertion group.
A verb dhsolve does not have yet shows as `not ok` with the reason; nothing is skipped.
On a failure the first offending record is printed as `#` lines: robot, input, expected, got.
"""
import functools
import json
import math
import os
import subprocess
import sys

import numpy as np

import tap

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, '..', 'scripts'))
import closed_forms as cf  # noqa: E402

DHSOLVE = os.environ.get('DHSOLVE', './dhsolve')
NCONF = 50
TASK_NAMES = ['x', 'y', 'z', 'rx', 'ry', 'rz']
KEYS = {
    'fk': {'T'},
    'jac': {'J'},
    'rank': {'rank', 'full', 'singular', 'sigma', 'manipulability', 'condition', 'lost', 'null', 'singularity',
             'task'},
    'dyn': {'D', 'C', 'g', 'christoffel'},
    'id': {'tau'},
    'fd': {'qdd'},
}


def fmt(x):
    return repr(float(x))


def record(*vecs):
    return ' '.join(fmt(x) for v in vecs for x in v)


def robot_path(name):
    return os.path.join('robots', name + '.dh')


def run(verb, robot, records, opts=()):
    """(list of json objects, None) or (None, reason)"""
    cmd = [DHSOLVE, verb, robot_path(robot), '--format', 'json'] + list(opts)
    try:
        p = subprocess.run(cmd, input='\n'.join(records) + '\n', capture_output=True,
                           text=True, timeout=120)
    except FileNotFoundError:
        return None, '%s not found (build it with make)' % DHSOLVE
    except subprocess.TimeoutExpired:
        return None, '%s timed out' % ' '.join(cmd)
    err = p.stderr.strip().splitlines()
    first = err[0] if err else ''
    if p.returncode == 2 and 'unknown verb' in p.stderr:
        return None, "verb '%s' not implemented yet (dhsolve exit 2: %s)" % (verb, first)
    if p.returncode != 0:
        return None, '%s exited %d: %s' % (' '.join(cmd), p.returncode, first)
    lines = [ln for ln in p.stdout.splitlines() if ln.strip()]
    if len(lines) != len(records):
        return None, '%s: %d output lines for %d records' % (' '.join(cmd), len(lines),
                                                              len(records))
    try:
        return [json.loads(ln) for ln in lines], None
    except ValueError as ex:
        return None, '%s: bad json (%s)' % (' '.join(cmd), ex)


def arr(x):
    return np.array([np.nan if v is None else v for v in np.ravel(np.array(x, dtype=object))],
                    dtype=float).reshape(np.shape(np.array(x, dtype=object)))


def maxabs(a):
    a = np.asarray(a, dtype=float)
    return float(np.max(np.abs(a))) if a.size else 0.0


def close(got, want, tol, relative):
    """|got - want| <= tol (absolute) or tol * max|want| (relative; 1 when want is 0)"""
    got, want = np.asarray(got, float), np.asarray(want, float)
    if got.shape != want.shape:
        return False, 'shape %s, expected %s' % (got.shape, want.shape)
    scale = (maxabs(want) or 1.0) if relative else 1.0
    err = maxabs(got - want) if got.size else 0.0
    if not np.isfinite(err) or err > tol * scale:
        return False, 'max error %.3g > %.3g' % (err, tol * scale)
    return True, ''


def show(a):
    return np.array2string(np.asarray(a, float), precision=17, separator=', ',
                           max_line_width=200)


def group(desc, objs, reason, items, fn):
    """one TAP line: fn(obj, item) -> (ok, expected, got, why) for every record; the first
    failure is reported with its input"""
    if objs is None:
        tap.check(False, desc, reason)
        return
    for obj, item in zip(objs, items):
        try:
            ok, want, got, why = fn(obj, item)
        except (KeyError, TypeError, ValueError, IndexError) as ex:
            ok, want, got, why = False, None, obj, 'bad output: %r' % (ex,)
        if not ok:
            detail = 'input: %s\nwhy: %s' % (item['rec'], why)
            if want is not None:
                detail += '\nexpected: %s' % (show(want) if not isinstance(want, str) else want)
            detail += '\ngot: %s' % (show(got) if isinstance(got, (list, np.ndarray))
                                     and not isinstance(got, dict) else json.dumps(got))
            tap.check(False, desc, detail)
            return
    tap.check(True, desc)


def verdict(ok_why, obj):
    """(ok, why) of a check on a whole output object -> group's (ok, expected, got, why)"""
    return ok_why[0], None, obj, ok_why[1]


def keys_group(verb, robot, objs, reason):
    want = KEYS[verb]

    def fn(obj, item):
        ks = set(obj)
        return ks == want, ' '.join(sorted(want)), obj, \
            'keys %s, CONTRACT.md names %s' % (sorted(ks), sorted(want))
    group('%s %s: json keys are those of CONTRACT.md' % (verb, robot), objs, reason,
          [dict(rec='(every record)')] * (len(objs) if objs else 0), fn)


def random_q(rng, name, count=NCONF):
    n = cf.NQ[name]
    if name in cf.PRISMATIC:
        return [rng.uniform(-0.3, 0.3, n) for _ in range(count)]
    return [rng.uniform(-math.pi, math.pi, n) for _ in range(count)]


# ---------------------------------------------------------------------------------------
# the references themselves (symbolic proofs and the stated facts of robots/README, "The numbers")

def test_references():
    for ok, desc in cf.all_checks():
        tap.check(ok, 'closed form: ' + desc)


# ---------------------------------------------------------------------------------------
# fk and jac

KIN_ROBOTS = ('ppp', 'planar2', 'planar2-remote', 'fivebar', 'fivebar-decoupled', 'ur5',
              'ur5-seed', 'arm6')


def test_kinematics():
    for seed, name in enumerate(KIN_ROBOTS):
        rng = np.random.default_rng(1000 + seed)
        qs = random_q(rng, name)
        items = [dict(q=q, rec=record(q)) for q in qs]
        recs = [it['rec'] for it in items]
        objs, reason = run('fk', name, recs)
        keys_group('fk', name, objs, reason)

        def fT(obj, it, name=name):
            got, want = arr(obj['T']), cf.fk(name, it['q'])
            ok, why = close(got, want, 1e-12, False)
            return ok, want, got, why
        group('fk %s: T equals the closed form at %d random q (1e-12 abs)' % (name, NCONF),
              objs, reason, items, fT)

        objs, reason = run('jac', name, recs)
        keys_group('jac', name, objs, reason)

        def fJ(obj, it, name=name):
            got, want = arr(obj['J']), cf.jac(name, it['q'])
            ok, why = close(got, want, 1e-12, False)
            return ok, want, got, why
        group('jac %s: J (6 x n, tool origin, base axes) equals the closed form at %d random q '
              '(1e-12 abs)' % (name, NCONF), objs, reason, items, fJ)


def test_ur5_seed():
    """T_seed(q') = B T_ur5(q) E with q' = sign * q + offset, from dhsolve's own outputs"""
    rng = np.random.default_rng(2000)
    qs = random_q(rng, 'ur5')
    qps = [cf.ur5_seed_from_ur5(q) for q in qs]
    items = [dict(q=q, qp=qp, rec='ur5: %s | ur5-seed: %s' % (record(q), record(qp)))
             for q, qp in zip(qs, qps)]
    fu, ru = run('fk', 'ur5', [record(q) for q in qs])
    fs, rs = run('fk', 'ur5-seed', [record(qp) for qp in qps])
    desc = "fk ur5-seed vs ur5: T_seed(q1-pi, q2-pi/2, q3, pi/2-q4, q5, q6-pi) = B T_ur5(q) E, " \
           "B = E = I (1e-12 abs)"
    if fu is None or fs is None:
        tap.check(False, desc, ru or rs)
    else:
        pairs = list(zip(fu, fs))

        def f(pair, it):
            want = cf.UR5_SEED_B @ arr(pair[0]['T']) @ cf.UR5_SEED_E
            got = arr(pair[1]['T'])
            ok, why = close(got, want, 1e-12, False)
            return ok, want, got, why
        group(desc, pairs, None, items, f)
    ju, ru = run('jac', 'ur5', [record(q) for q in qs])
    js, rs = run('jac', 'ur5-seed', [record(qp) for qp in qps])
    desc = 'jac ur5-seed vs ur5: J_seed(q\') diag(1,1,1,-1,1,1) = J_ur5(q) (1e-12 abs)'
    if ju is None or js is None:
        tap.check(False, desc, ru or rs)
    else:
        def g(pair, it):
            want = arr(pair[0]['J'])
            got = arr(pair[1]['J']) @ np.diag(cf.UR5_SEED_SIGN)
            ok, why = close(got, want, 1e-12, False)
            return ok, want, got, why
        group(desc, list(zip(ju, js)), None, items, g)


# ---------------------------------------------------------------------------------------
# rank

def task_jac(name, q):
    return cf.jac(name, q)[cf.task_rows(name), :]


def detj(name, q):
    if name == 'ur5':
        return cf.ur5_detj(q)
    if name == 'arm6':
        return cf.arm6_detj(q)
    return cf.planar_detj(name, q)


def rank_configs(name, rng):
    """(family name, description, list of q) with the regular family first"""
    fams = []
    reg = []
    while len(reg) < NCONF:
        q = random_q(rng, name, 1)[0]
        if abs(detj(name, q)) > 1e-3:
            reg.append(q)
    fams.append(('regular', 'random q with |det J| > 1e-3', reg))

    def sample(make, count=12, guard=None):
        out = []
        while len(out) < count:
            q = make(random_q(rng, name, 1)[0], len(out))
            if guard is None or guard(q):
                out.append(q)
        return out
    if name in ('ur5', 'arm6'):
        # the three factors of det J: s3 (elbow), s5 (wrist), the shoulder factor
        shoulder = functools.partial(cf.shoulder_factor, name)

        def setter(k, value):
            def f(q, i):
                q[k] = value(q) + (0.0, math.pi)[i % 2]
                return q
            return f
        fams.append(('wrist', 'q5 = 0, pi', sample(
            setter(4, lambda q: 0.0),
            guard=lambda q: abs(math.sin(q[2])) > 0.1 and abs(shoulder(q)) > 0.05)))
        fams.append(('elbow', 'q3 = 0, pi', sample(
            setter(2, lambda q: 0.0),
            guard=lambda q: abs(math.sin(q[4])) > 0.1 and abs(shoulder(q)) > 0.05)))
        fams.append(('shoulder', 'q2 solves %s = 0' % cf.SHOULDER_TEXT[name], sample(
            setter(1, functools.partial(cf.shoulder_q2, name)),
            guard=lambda q: abs(math.sin(q[2])) > 0.1 and abs(math.sin(q[4])) > 0.1)))
    elif name == 'planar2':
        def fold(q, i):
            q[1] = (0.0, math.pi)[i % 2]
            return q
        fams.append(('q2 = 0, pi', 'q2 = 0, pi', sample(fold)))
    elif name == 'planar2-remote':
        def fold(q, i):
            q[1] = q[0] + (0.0, math.pi)[i % 2]
            return q
        fams.append(('q2 = q1, q1 + pi', 'q2 = q1, q1 + pi', sample(fold)))
    return fams


def tool_axes(name, q, J):
    Rt = cf.fk(name, q)[:3, :3].T
    Jt = np.vstack([Rt @ J[:3], Rt @ J[3:]])
    return Jt[cf.task_rows(name), :]


def check_rank_record(name, q, obj, want_rank):
    """(ok, why) for one rank record"""
    Jt = task_jac(name, q)
    m, n = Jt.shape
    full = min(m, n)
    task = ' '.join(TASK_NAMES[r] for r in cf.task_rows(name))
    if obj['rank'] != want_rank or obj['full'] != full or obj['singular'] != (want_rank < full):
        return False, 'rank %s full %s singular %s, expected %d %d %s' % (
            obj['rank'], obj['full'], obj['singular'], want_rank, full, want_rank < full)
    if obj['task'] != task:
        return False, 'task %r, expected %r' % (obj['task'], task)
    return True, ''


def check_spaces(name, q, obj, want_rank):
    """lost: m-vectors, unit, orthonormal, orthogonal to the columns of the task J;
    null: n-vectors, unit, J n = 0"""
    Jt = task_jac(name, q)
    m, n = Jt.shape
    full = min(m, n)
    scale = maxabs(Jt)
    lost = arr(obj['lost']).reshape(-1, m) if obj['lost'] else np.zeros((0, m))
    null = arr(obj['null']).reshape(-1, n) if obj['null'] else np.zeros((0, n))
    if lost.shape[0] != m - want_rank:
        return False, '%d lost vectors, expected %d (m - rank)' % (lost.shape[0], m - want_rank)
    if null.shape[0] != n - want_rank:
        return False, '%d null vectors, expected %d (n - rank)' % (null.shape[0], n - want_rank)
    if lost.shape[0] and maxabs(lost @ lost.T - np.eye(lost.shape[0])) > 1e-9:
        return False, 'lost vectors are not orthonormal: %s' % show(lost)
    if null.shape[0] and maxabs(null @ null.T - np.eye(null.shape[0])) > 1e-9:
        return False, 'null vectors are not orthonormal: %s' % show(null)
    if lost.shape[0]:
        r = maxabs(lost @ Jt)
        if r > 1e-9 * scale:
            alt = maxabs(lost @ tool_axes(name, q, cf.jac(name, q)))
            hint = ' (in tool axes: %.3g)' % alt if alt <= 1e-9 * scale else ''
            return False, 'lost^T J = %.3g, not 0: lost %s, J %s%s' % (r, show(lost), show(Jt),
                                                                    hint)
    if null.shape[0]:
        r = maxabs(Jt @ null.T)
        if r > 1e-9 * scale:
            return False, 'J null = %.3g, not 0: null %s' % (r, show(null))
    del full
    return True, ''


def test_rank():
    for seed, name in enumerate(('ur5', 'arm6', 'planar2', 'planar2-remote')):
        rng = np.random.default_rng(3000 + seed)
        fams = rank_configs(name, rng)
        items, spans = [], []
        for fam, fdesc, qs in fams:
            start = len(items)
            items += [dict(q=q, rec=record(q)) for q in qs]
            spans.append((fam, fdesc, start, len(items)))
        objs, reason = run('rank', name, [it['rec'] for it in items])
        keys_group('rank', name, objs, reason)
        full = min(len(cf.task_rows(name)), cf.NQ[name])
        for fam, fdesc, a, b in spans:
            sub = objs[a:b] if objs else None
            its = items[a:b]
            want_rank = full if fam == 'regular' else full - 1
            group('rank %s %s (%s, %d q): rank %d of %d' % (name, fam, fdesc, b - a, want_rank,
                                                            full), sub, reason, its,
                  lambda o, it, wr=want_rank, name=name:
                  verdict(check_rank_record(name, it['q'], o, wr), o))
            if fam == 'regular':
                def fs(o, it, name=name):
                    want = np.linalg.svd(task_jac(name, it['q']), compute_uv=False)
                    got = arr(o['sigma'])
                    ok, why = close(got, want, 1e-9, True)
                    return ok, want, got, why
                group('rank %s regular: sigma are the singular values of the closed-form task J '
                      '(1e-9 rel)' % name, sub, reason, its, fs)

                def fm(o, it, name=name):
                    want = abs(detj(name, it['q']))
                    got = o['manipulability']
                    ok = got is not None and abs(got - want) <= 1e-9 * want
                    return ok, [want], [got], 'manipulability %r, |det J| %r' % (got, want)
                group('rank %s regular: manipulability = |det J| of the closed form (1e-9 rel)'
                      % name, sub, reason, its, fm)

                def fc(o, it, name=name):
                    s = np.linalg.svd(task_jac(name, it['q']), compute_uv=False)
                    want = s[0] / s[-1]
                    got = o['condition']
                    ok = got is not None and abs(got - want) <= 1e-8 * want
                    return ok, [want], [got], 'condition %r, sigma_max/sigma_min %r' % (got, want)
                group('rank %s regular: condition = sigma_max / sigma_min of the closed-form '
                      'task J (1e-8 rel)' % name, sub, reason, its, fc)
            else:
                group('rank %s %s: lost is unit and orthogonal to the columns of the task J; null '
                      'is unit with J null = 0' % (name, fam), sub, reason, its,
                      lambda o, it, wr=want_rank, name=name:
                      verdict(check_spaces(name, it['q'], o, wr), o))


# ---------------------------------------------------------------------------------------
# dynamics

def test_dynamics():
    for seed, name in enumerate(cf.DYN_NAMES):
        rng = np.random.default_rng(4000 + seed)
        n = cf.NQ[name]
        qs = random_q(rng, name)
        qds = [rng.uniform(-2, 2, n) for _ in range(NCONF)]
        qdds = [rng.uniform(-3, 3, n) for _ in range(NCONF)]
        items = [dict(q=q, qd=qd, qdd=qdd, rec=record(q, qd)) for q, qd, qdd in zip(qs, qds, qdds)]
        objs, reason = run('dyn', name, [it['rec'] for it in items], ['--christoffel'])
        keys_group('dyn', name, objs, reason)

        def mk(key, ref, tol, what):
            def f(o, it):
                got = arr(o[key])
                want = ref(it)
                ok, why = close(got, want, tol, True)
                return ok, want, got, why
            group('dyn %s: %s equals the closed form at %d random (q, qd) (%g rel)'
                  % (name, what, NCONF, tol), objs, reason, items, f)
        mk('D', lambda it, name=name: cf.mass(name, it['q']), 1e-9, 'D')
        mk('g', lambda it, name=name: cf.gravity(name, it['q']), 1e-9, 'g = dV/dq')
        mk('christoffel', lambda it, name=name: cf.christoffel(name, it['q']), 1e-8,
           'christoffel c[i][j][k]')
        mk('C', lambda it, name=name: cf.coriolis(name, it['q'], it['qd']), 1e-8,
           'C = sum_i c_ijk qd_i')

        id_items = [dict(it, rec=record(it['q'], it['qd'], it['qdd'])) for it in items]
        tobjs, treason = run('id', name, [it['rec'] for it in id_items])
        keys_group('id', name, tobjs, treason)

        def ftau(o, it, name=name):
            got = arr(o['tau'])
            want = cf.inverse(name, it['q'], it['qd'], it['qdd'])
            ok, why = close(got, want, 1e-9, True)
            return ok, want, got, why
        group('id %s: tau = D qdd + C qd + phi equals the closed form (1e-9 rel)' % name,
              tobjs, treason, id_items, ftau)

        taus = [cf.inverse(name, it['q'], it['qd'], it['qdd']) for it in items]
        fd_items = [dict(it, rec=record(it['q'], it['qd'], t)) for it, t in zip(items, taus)]
        fobjs, freason = run('fd', name, [it['rec'] for it in fd_items])
        keys_group('fd', name, fobjs, freason)

        def fqdd(o, it):
            got = arr(o['qdd'])
            ok, why = close(got, it['qdd'], 1e-8, True)
            return ok, it['qdd'], got, why
        group('fd %s: fd(q, qd, tau_closed_form(q, qd, qdd)) = qdd (1e-8 rel)' % name,
              fobjs, freason, fd_items, fqdd)

        if tobjs is None:
            tap.check(False, 'fd %s: fd(q, qd, id(q, qd, qdd)) = qdd (1e-8 rel)' % name, treason)
            continue
        rt_items = [dict(it, rec=record(it['q'], it['qd'], arr(o['tau'])))
                    for it, o in zip(items, tobjs)]
        robjs, rreason = run('fd', name, [it['rec'] for it in rt_items])
        group('fd %s: fd(q, qd, id(q, qd, qdd)) = qdd (1e-8 rel)' % name, robjs, rreason,
              rt_items, fqdd)


def main():
    os.chdir(os.path.join(HERE, '..'))
    test_references()
    test_kinematics()
    test_ur5_seed()
    test_rank()
    test_dynamics()
    return tap.done()


if __name__ == '__main__':
    sys.exit(main())
