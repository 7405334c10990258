#!/usr/bin/env python3
"""test_ident.py - traj, regress and ident through the command line, as pipes.

traj's records are id's; regress times the file's own parameters (regress --names -f json)
equals id's tau (both methods); ident on synthetic data (traj --fourier | id) recovers the
base parameters, which the test computes itself from the true parameters and the exact
combinations ident reports ("terms"); with Gaussian noise the estimates lie within 3
reported sigma.  fixed seeds; one TAP line per check.
"""
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

DHSOLVE = os.environ.get('DHSOLVE', './dhsolve')
ROBOTS = ['ur5', 'puma560', 'panda', 'planar2-remote', 'fivebar', 'stanford', 'ppp', 'arm6']


class Tap:
    def __init__(self):
        self.n = 0
        self.failed = 0

    def check(self, ok, desc, detail=''):
        self.n += 1
        print('%s %d - %s' % ('ok' if ok else 'not ok', self.n, desc))
        if not ok:
            self.failed += 1
            for line in str(detail).splitlines():
                print('#   ' + line)
        sys.stdout.flush()


def run(args, stdin=None, ok=True):
    p = subprocess.run([DHSOLVE] + args, input=stdin, capture_output=True, text=True)
    if ok and p.returncode != 0:
        raise RuntimeError('%s: exit %d: %s' % (' '.join(args), p.returncode, p.stderr))
    return p


def rows(text):
    return np.array([[float(x) for x in line.split()] for line in text.splitlines() if line.strip()])


def robot(name):
    return 'robots/%s.dh' % name


tap = Tap()

# ---- traj ----
out = run(['traj', robot('ur5'), 'qz', 'home', '--time', '2', '--dt', '0.01']).stdout
R = rows(out)
home = np.radians([0, -90, 90, -90, -90, 0])
tap.check(R.shape == (201, 18), 'traj ur5 qz home --time 2 --dt 0.01: 201 records of q qd qdd', R.shape)
tap.check(np.array_equal(R[0], np.zeros(18)) and np.array_equal(R[-1, :6], home) and np.array_equal(R[-1, 6:], np.zeros(12)),
          'traj: the end points exactly, at rest, qdd = 0 (quintic)', (R[0], R[-1]))
tau = run(['id', robot('ur5')], stdin=out)
tap.check(len(tau.stdout.splitlines()) == 201, 'traj | id: a torque a record')
# qd and qdd against central differences of q
h = 0.01
dq = (R[2:, :6] - R[:-2, :6]) / (2 * h)
ddq = (R[2:, 6:12] - R[:-2, 6:12]) / (2 * h)
tap.check(np.abs(dq - R[1:-1, 6:12]).max() < 1e-3 * np.abs(R[:, 6:12]).max() and
          np.abs(ddq - R[1:-1, 12:]).max() < 1e-3 * np.abs(R[:, 12:]).max(),
          'traj: qd, qdd agree with central differences of q and qd',
          (np.abs(dq - R[1:-1, 6:12]).max(), np.abs(ddq - R[1:-1, 12:]).max()))
js = [json.loads(x) for x in run(['traj', robot('planar2'), 'qz', 'bent', 'straight', '--steps', '10', '-f', 'json']).stdout.splitlines()]
tap.check(len(js) == 11 and set(js[0]) == {'t', 'q', 'qd', 'qdd'} and js[-1]['t'] == 2 and js[5]['t'] == 1,
          'traj json: t q qd qdd; one second a segment by default', js[:1])
tap.check(js[5]['q'] == [math.radians(30), math.radians(60)] and js[5]['qd'] == [0, 0],
          'traj: the via point exactly; its velocity 0 where the slopes change sign', js[5])
csv = run(['traj', robot('planar2'), 'qz', 'bent', '--steps', '4', '-f', 'csv', '--profile', 'trapezoid']).stdout.splitlines()
tap.check(csv[0].split(',')[0] == 't' and len(csv) == 6, 'traj csv: t first, a header', csv[0])
js = [json.loads(x) for x in run(['traj', robot('planar2'), 'qz', 'bent', '--time', '2', '--steps', '4', '-f', 'json']).stdout.splitlines()]
tap.check([j['t'] for j in js] == [0, 0.5, 1, 1.5, 2], 'traj --time T --steps N: N equal steps over T', [j['t'] for j in js])
p = run(['traj', robot('planar2'), 'qz', 'bent', '--dt', '0.1', '--steps', '4'], ok=False)
tap.check(p.returncode == 2 and 'traj: give --dt or --steps, not both' in p.stderr, 'traj: --dt and --steps exclude each other', p.stderr)
deg = rows(run(['traj', robot('planar2'), '0', '0', '30', '90', '--deg', '--steps', '2']).stdout)
tap.check(np.allclose(deg[-1, :2], [30, 90], rtol=0, atol=1e-12), 'traj --deg: points and output in degrees', deg[-1])
for name in ['ur5', 'panda', 'puma560']:
    R = rows(run(['traj', robot(name), '--fourier', '--period', '5', '--seed', '4', '--dt', '0.005']).stdout)
    n = R.shape[1] // 3
    info = run(['info', robot(name), '-f', 'json']).stdout
    lim = json.loads(info).get('limits')
    ok = np.abs(R[:, n:2 * n]).max() <= 1.5 * 1.001 and np.abs(R[:, 2 * n:]).max() <= 5 * 1.001
    detail = (np.abs(R[:, n:2 * n]).max(), np.abs(R[:, 2 * n:]).max())
    if lim:
        lo = np.array([x[0] if x else -np.inf for x in lim]) if isinstance(lim[0], list) else None
        if lo is not None:
            hi = np.array([x[1] if x else np.inf for x in lim])
            ok = ok and (R[:, :n] >= lo).all() and (R[:, :n] <= hi).all()
    tap.check(ok and np.allclose(R[0, :n], R[-1, :n], atol=1e-12), 'traj --fourier %s: periodic, rates within 1.5 rad/s and 5 rad/s^2' % name, detail)
# limits: panda's q4 lies in [-3.07, -0.07]
P = rows(run(['traj', robot('panda'), '--fourier', '--seed', '9']).stdout)
lims = [(-2.8973, 2.8973), (-1.7628, 1.7628), (-2.8973, 2.8973), (-3.0718, -0.0698), (-2.8973, 2.8973), (-0.0175, 3.7525), (-2.8973, 2.8973)]
tap.check(all(lo - 1e-9 <= P[:, k].min() and P[:, k].max() <= hi + 1e-9 for k, (lo, hi) in enumerate(lims)),
          'traj --fourier panda: every joint inside its limits', [(P[:, k].min(), P[:, k].max()) for k in range(7)])

# ---- regress ----
rng = np.random.default_rng(5)
for name in ROBOTS + ['ur10', 'fivebar-decoupled', 'planar2']:
    meta = json.loads(run(['regress', robot(name), '--names', '-f', 'json']).stdout)
    pi = np.array(meta['pi'])
    n = len(json.loads(run(['traj', robot(name), '--fourier', '--steps', '1', '-f', 'json']).stdout.splitlines()[0])['q'])
    X = rng.uniform(-1.5, 1.5, size=(20, 3 * n))
    X[0, n] = 0
    text = '\n'.join(' '.join(repr(float(v)) for v in x) for x in X) + '\n'
    Y = rows(run(['regress', robot(name), '--limits', 'ignore'], stdin=text).stdout).reshape(20, n, len(pi))
    worst = 0
    for method in ['newton-euler', 'lagrange']:
        T = rows(run(['id', robot(name), '--method', method, '--limits', 'ignore'], stdin=text).stdout)
        terms = np.abs(Y * pi).sum(axis=2).max(axis=1, keepdims=True)
        worst = max(worst, (np.abs(Y @ pi - T) / terms).max())
    tap.check(worst <= 1e-12, 'regress %s: Y pi = id tau (both methods), %.1e of the terms' % (name, worst), worst)


# ---- ident ----
def synth(name, seed, steps=3000, period=10):
    traj = run(['traj', robot(name), '--fourier', '--period', str(period), '--seed', str(seed), '--steps', str(steps)]).stdout
    return rows(run(['id', robot(name), '--echo'], stdin=traj).stdout)


def ident(name, data, extra=()):
    text = '\n'.join(' '.join(repr(float(v)) for v in x) for x in data) + '\n'
    p = run(['ident', robot(name), '-f', 'json'] + list(extra), stdin=text, ok=False)
    return p, (json.loads(p.stdout) if p.returncode == 0 else None)


def truth(name, rep):
    meta = json.loads(run(['regress', robot(name), '--names', '-f', 'json']).stdout)
    pi = dict(zip(meta['names'], meta['pi']))
    return np.array([sum(c * pi[k] for k, c in b['terms'].items()) for b in rep['base']])


for name in ['ur5', 'puma560', 'panda', 'planar2-remote', 'fivebar']:
    D = synth(name, 1)
    n = D.shape[1] // 4
    p, rep = ident(name, D, ['--holdout', '0.2'])
    if rep is None:
        tap.check(False, 'ident %s noiseless' % name, p.stderr)
        continue
    beta = np.array([b['value'] for b in rep['base']])
    true = truth(name, rep)
    scale = np.abs(true).max()
    err = np.abs(beta - true) / np.maximum(np.abs(true), 1e-3 * scale)
    tau_rms = np.sqrt((D[:, 3 * n:] ** 2).mean(axis=0))
    hold = np.array(rep['holdout_rms']) / tau_rms
    tap.check(err.max() <= 1e-8, 'ident %s noiseless: %d base parameters to %.1e relative (condition %.3g)'
              % (name, rep['rank'], err.max(), rep['condition']), err.max())
    tap.check(hold.max() <= 1e-9 and rep['holdout'] == len(D) - rep['samples'],
              'ident %s noiseless: held-out tau to %.1e of its rms' % (name, hold.max()), hold)

# noise: sigma_j = 1 % of each joint's rms torque; 5 seeds
for name in ['ur5', 'puma560', 'panda', 'planar2-remote']:
    inside = total = 0
    rms_ratio = []
    for seed in range(5):
        D = synth(name, 11 + seed, steps=4000)
        n = D.shape[1] // 4
        sig = 0.01 * np.sqrt((D[:, 3 * n:] ** 2).mean(axis=0))
        g = np.random.default_rng(100 + seed)
        Dn = D.copy()
        Dn[:, 3 * n:] += g.normal(size=(len(D), n)) * sig
        p, rep = ident(name, Dn)
        if rep is None:
            break
        beta = np.array([b['value'] for b in rep['base']])
        s = np.array([b['sigma'] for b in rep['base']])
        true = truth(name, rep)
        inside += int((np.abs(beta - true) <= 3 * s).sum())
        total += len(beta)
        rms_ratio.extend(np.array(rep['residual_rms']) / sig)
    frac = inside / max(total, 1)
    rr = np.array(rms_ratio)
    tap.check(total > 0 and frac >= 0.95, 'ident %s noisy (5 seeds): %.1f %% of estimates within 3 sigma' % (name, 100 * frac),
              p.stderr if rep is None else frac)
    tap.check(total > 0 and np.abs(rr - 1).max() <= 0.1, 'ident %s noisy: residual rms = sigma within %.1f %%'
              % (name, 100 * np.abs(rr - 1).max() if len(rr) else 0), rr)

# --derive: t q tau only, rates from the zero-phase filter (100 Hz, cut-off 10 Hz)
csvt = run(['traj', robot('ur5'), '--fourier', '--seed', '2', '--dt', '0.01', '-f', 'csv']).stdout.splitlines()[1:]
T = np.array([[float(v) for v in line.split(',')] for line in csvt])
tau = rows(run(['id', robot('ur5')], stdin='\n'.join(' '.join(repr(float(v)) for v in x[1:]) for x in T) + '\n').stdout)
D = np.hstack([T[:, :7], tau])
p, rep = ident('ur5', D, ['--derive', '--holdout', '0.2'])
if rep is None:
    tap.check(False, 'ident --derive', p.stderr)
else:
    rel = np.array(rep['holdout_rms']) / np.sqrt((tau ** 2).mean(axis=0))
    tap.check(rel.max() < 1e-3 and rep['samples'] + rep['holdout'] == len(D) - 2 * 20,
              'ident --derive ur5: held-out tau to %.1e of its rms from q alone (20 records dropped at each end)'
              % rel.max(), (rel, rep['samples'], rep['holdout']))
p, rep = ident('ur5', D[::2], ['--derive', '--cutoff', '30'])
tap.check(p.returncode == 2 and 'not below half the sampling rate' in p.stderr, 'ident --derive: a cut-off above Nyquist is a usage error', p.stderr)

# --write: data from a hidden "true" UR5 (masses x 1.2, centres of mass moved, inertia x 1.3),
# identified against the shipped file; the written file predicts the true torques
import tempfile
tmp = tempfile.mkdtemp()
lines = []
for line in open(robot('ur5')).read().splitlines():
    t = line.split()
    if t and t[0] == 'body':
        v = [float(x) for x in t[2:]]
        v[0] *= 1.2; v[1] += 0.01; v[2] -= 0.005; v[3] += 0.003
        v[4:7] = [x * 1.3 for x in v[4:7]]
        line = 'body %s %s' % (t[1], ' '.join(repr(x) for x in v))
    lines.append(line)
true_file = os.path.join(tmp, 'ur5-true.dh')
open(true_file, 'w').write('\n'.join(lines) + '\n')
traj = run(['traj', robot('ur5'), '--fourier', '--seed', '3', '--steps', '3000']).stdout
D = run(['id', true_file, '--echo'], stdin=traj).stdout
out_file = os.path.join(tmp, 'ur5-ident.dh')
p = run(['ident', robot('ur5'), '--write', out_file], stdin=D, ok=False)
if p.returncode != 0:
    tap.check(False, 'ident --write', p.stderr)
else:
    held = run(['traj', robot('ur5'), '--fourier', '--seed', '8', '--steps', '200']).stdout
    want = rows(run(['id', true_file], stdin=held).stdout)
    got = rows(run(['id', out_file], stdin=held).stdout)
    err = np.abs(got - want).max() / np.abs(want).max()
    info = run(['info', out_file])
    tap.check(err < 1e-9 and info.returncode == 0,
              'ident --write: the file written for a hidden true UR5 predicts its held-out torques to %.1e' % err, err)
# with torque noise: bodies a solid can have (the loader warns of nothing), giving the
# identified base parameters exactly where such bodies exist, else within 3 sigma (a warning)
for sig_n in [0.002, 0.05]:
    Dn = rows(D)
    Dn[:, 18:] += np.random.default_rng(3).normal(size=(len(Dn), 6)) * sig_n
    out_file = os.path.join(tmp, 'ur5-noisy.dh')
    p, rep = ident('ur5', Dn, ['--write', out_file])
    if rep is None:
        tap.check(False, 'ident --write, noise %g' % sig_n, p.stderr)
        continue
    meta = json.loads(run(['regress', out_file, '--names', '-f', 'json']).stdout)
    pi_w = dict(zip(meta['names'], meta['pi']))
    bw = np.array([sum(c * pi_w[k] for k, c in b['terms'].items()) for b in rep['base']])
    bh = np.array([b['value'] for b in rep['base']])
    sg = np.array([b['sigma'] for b in rep['base']])
    off = np.abs(bw - bh) / sg
    warned = 'no physically consistent bodies' in p.stderr
    loads = run(['info', out_file], ok=False)
    tap.check(loads.returncode == 0 and 'warning' not in loads.stderr and
              (off.max() <= 3 if warned else (np.abs(bw - bh) <= 1e-9 * np.abs(bh).max()).all()),
              'ident --write, torque noise %g N m: consistent bodies, base parameters %s (%.2g sigma)'
              % (sig_n, 'within 3 sigma, said' if warned else 'exactly', off.max()), (p.stderr, loads.stderr))
for name in ['puma560', 'planar2-remote', 'fivebar']:
    out_file = os.path.join(tmp, name + '.dh')
    D = run(['id', robot(name), '--echo'], stdin=run(['traj', robot(name), '--fourier', '--seed', '3', '--steps', '2000']).stdout).stdout
    p = run(['ident', robot(name), '--write', out_file], stdin=D, ok=False)
    held = run(['traj', robot(name), '--fourier', '--seed', '8', '--steps', '100']).stdout
    ok = p.returncode == 0
    err = np.abs(rows(run(['id', out_file], stdin=held).stdout) - rows(run(['id', robot(name)], stdin=held).stdout)).max() if ok else 1
    tap.check(ok and err < 1e-9 * 10, 'ident --write %s: drives and planar bodies round-trip (%.1e N m)' % (name, err), p.stderr)
# torques of the wrong sign force negative masses: a clear message, nothing written
Dm = rows(D)
Dm[:, 3 * 2:] *= -1
bad_file = os.path.join(tmp, 'bad.dh')
p, rep = ident('fivebar', Dm, ['--write', bad_file])
tap.check(p.returncode == 1 and 'negative mass' in p.stderr and not os.path.exists(bad_file),
          'ident --write: data that force a negative mass say so, and write nothing', p.stderr)

# too little excitation: a move of three joints sees nothing of the others
D = rows(run(['id', robot('ur5'), '--echo'], stdin=run(['traj', robot('ur5'), 'qz', 'home', '--steps', '400']).stdout).stdout)
p, rep = ident('ur5', D)
tap.check(p.returncode == 1 and 'too little excitation' in p.stderr and '_' in p.stderr.split('separate')[-1],
          'ident: too little excitation names the parameters it cannot see', p.stderr)

# 10^5 samples of a six-joint arm
D = run(['id', robot('ur5'), '--echo'], stdin=run(['traj', robot('ur5'), '--fourier', '--steps', '99999']).stdout).stdout
t0 = time.time()
p = run(['ident', robot('ur5'), '--holdout', '0.1'], stdin=D)
dt = time.time() - t0
print('# ident ur5, 10^5 records: %.2f s' % dt)
if DHSOLVE.endswith('-san'):
    tap.n += 1
    print('ok %d - # SKIP ident on 10^5 records: %.2f s under the sanitizers, not timed' % (tap.n, dt))
else:
    tap.check(dt < 4, 'ident on 10^5 records of the UR5: %.2f s (2 s target; 4 s bound for a loaded machine)' % dt, dt)


# ---- observe ----
def observed(name, state, torque, ext_of_t=None, time_=1.0, gain=10, rigid=False, stdin_torque=None):
    """sim with the total torque, observe told only the commanded part (zero): r is the
    external torque through the lag"""
    args = ['sim', robot(name)] + state + ['--time', str(time_)]
    args += ['--torque', torque] + (['--rigid'] if rigid else [])
    S = rows(run(args, stdin=stdin_torque).stdout)
    n = (S.shape[1] - 3) // 2
    rec = np.hstack([S[:, :1 + 2 * n], np.zeros((len(S), n))])
    text = '\n'.join(' '.join(repr(float(v)) for v in x) for x in rec) + '\n'
    extra = ['--gain', str(gain), '--limits', 'ignore'] + (['--rigid'] if rigid else [])
    return S[:, 0], rows(run(['observe', robot(name)] + extra, stdin=text).stdout)


t, r = observed('planar2', ['0.3', '0.2', '0', '0'], '0.5,-0.3')
want = np.outer(1 - np.exp(-10 * t), [0.5, -0.3])
tap.check(np.abs(r - want).max() < 1e-3 * 0.5, 'observe planar2: r = tau_ext (1 - exp(-K t)), max error %.1e' % np.abs(r - want).max())
steps = '\n'.join(['0 0'] * 500 + ['0.5 -0.3'] * 500) + '\n'
t, r = observed('planar2', ['0.3', '0.2', '0', '0'], '-', stdin_torque=steps, gain=25)
want = np.outer(np.where(t > 0.5, 1 - np.exp(-25 * (t - 0.5)), 0), [0.5, -0.3])
tap.check(np.abs(r - want).max() < 2e-2 * 0.5 and np.abs(r[t < 0.5]).max() < 1e-3,
          'observe planar2: a step of external torque at t = 0.5 s, the first-order lag (K = 25), max error %.1e'
          % np.abs(r - want).max())
t, r = observed('ur5', ['qr', '0', '0', '0', '0', '0', '0'], '0,0,0,0,0,0', time_=0.5)
g = rows(run(['dyn', robot('ur5'), 'qr', '0', '0', '0', '0', '0', '0', '-f', 'plain']).stdout)[0][-6:]
tap.check(np.abs(r).max() < 1e-3 * np.abs(g).max(), 'observe ur5 falling freely: r ~ 0 (%.1e of gravity)' % (np.abs(r).max() / np.abs(g).max()))
tau_ext = np.array([40, -60, 20, 2, 1, 0.5])
t, r = observed('puma560', ['qz', '0.1', '-0.1', '0.1', '0.1', '0.1', '0.1'], ','.join(str(x) for x in tau_ext), time_=0.5, gain=20)
want = np.outer(1 - np.exp(-20 * t), tau_ext)
err = (np.abs(r - want) / np.abs(tau_ext)).max()
tap.check(err < 1e-3, 'observe puma560 with motor inertia and friction: r follows tau_ext to %.1e relative' % err)
js = run(['observe', robot('planar2'), '-f', 'json'], stdin='0 0 0 0 0 0 0\n0.01 0 0 0 0 0 0\n').stdout.splitlines()
tap.check(set(json.loads(js[1])) == {'t', 'r'}, 'observe json: t r', js)
p = run(['observe', robot('planar2')], stdin='0 0 0 0 0 0 0\n0 0 0 0 0 0 0\n', ok=False)
tap.check(p.returncode == 1 and '<stdin>:2: t does not increase' in p.stderr, 'observe: t must increase', p.stderr)
p = run(['observe', robot('planar2'), '--gain', '1,2,3'], stdin='', ok=False)
tap.check(p.returncode == 2 and '--gain' in p.stderr, 'observe: a bad --gain is a usage error', p.stderr)

print('1..%d' % tap.n)
sys.exit(1 if tap.failed else 0)
