#!/usr/bin/env python3
"""test_draw.py - draw's svg and html page against fk.

The svg must be well-formed XML whose frame origins sit where fk --all puts them, projected
with the view axes dhsolve(1) documents and the panel's scale and offset; the html page is
loaded in headless Chromium (Debian's chromium; SKIP without it): no console messages, the
slider position from the URL hash moves the arm, and the screenshots show the tool's marker
at fk's tool position and differ between two frames.  Fixed inputs, no network.
"""
import json
import math
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib
import xml.etree.ElementTree as ET

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dhtap import check, done, run, skip  # noqa: E402

SVG = '{http://www.w3.org/2000/svg}'





# the documented view axes: right, up (pixel x along right, pixel y against up)
S3, S2, S6 = math.sqrt(3), math.sqrt(2), math.sqrt(6)
VIEWS = {'front': ((1, 0, 0), (0, 0, 1)), 'side': ((0, 1, 0), (0, 0, 1)), 'top': ((1, 0, 0), (0, 1, 0)),
         'iso': ((-1 / S2, 1 / S2, 0), (-1 / S6, -1 / S6, 2 / S6))}


def fk_origins(robot, qargs):
    rc, out, err = run(['fk', robot, '--all', '-f', 'json'] + qargs)
    r = json.loads(out)
    base = np.array([0.0, 0.0, 0.0])
    pts = [base] + [np.array(F)[:3, 3] for F in r['frames']] + [np.array(r['T'])[:3, 3]]
    return pts


def project(p, view, s, x0, y0):
    right, up = VIEWS[view]
    return x0 + s * np.dot(right, p), y0 - s * np.dot(up, p)


def svg_origins(text):
    root = ET.fromstring(text)
    panels = []
    for g in root.iter(SVG + 'g'):
        if g.get('class') != 'panel':
            continue
        o = {int(c.get('data-frame')): (float(c.get('cx')), float(c.get('cy')))
             for c in g.iter(SVG + 'circle') if c.get('class') == 'origin'}
        panels.append((g.get('data-view'), float(g.get('data-scale')), float(g.get('data-x0')),
                       float(g.get('data-y0')), o))
    return root, panels


# ---- svg: well-formed, origins where fk says, in every view ----
cases = [('robots/ur5.dh', ['home']), ('robots/puma560.dh', ['qn']), ('robots/stanford.dh', ['0.3', '-0.5', '0.2', '0.4', '0.6', '-0.1']),
         ('robots/panda.dh', ['qr']), ('robots/fivebar.dh', ['1.2', '0.4']), ('robots/ppp.dh', ['0.1', '0.2', '0.3'])]
for robot, q in cases:
    for view in ('iso', 'front', 'side', 'top', 'all'):
        rc, out, err = run(['draw', robot, '--view', view] + q)
        try:
            root, panels = svg_origins(out)
        except ET.ParseError as e:
            check(False, 'draw %s %s --view %s: well-formed XML' % (robot, ' '.join(q), view), e)
            continue
        pts = fk_origins(robot, q)
        worst, count_ok = 0.0, len(panels) == (4 if view == 'all' else 1)
        for v, s, x0, y0, o in panels:
            count_ok &= sorted(o) == list(range(len(pts)))
            for i, p in enumerate(pts):
                if i in o:
                    x, y = project(p, v, s, x0, y0)
                    worst = max(worst, abs(x - o[i][0]), abs(y - o[i][1]))
            # inside the picture
            W, H = float(root.get('width')), float(root.get('height'))
            count_ok &= all(0 <= x <= W and 0 <= y <= H for x, y in o.values())
        check(rc == 0 and err == '' and count_ok and worst < 0.006,
              'draw %s %s --view %s: svg, %d panel(s), base, link and tool origins at fk\'s projection (%.3g px)'
              % (robot, ' '.join(q), view, len(panels), worst), err + ' ' + str([p[4] for p in panels])[:300])

# the pieces of the picture: a joint cylinder (a polygon) per revolute joint, 3 arrows a frame,
# a centre-of-mass sign per body, labels
rc, out, _ = run(['draw', 'robots/ur5.dh', 'home'])
root = ET.fromstring(out)
texts = [t.text for t in root.iter(SVG + 'text')]
polys = list(root.iter(SVG + 'polygon'))
com = [c for c in root.iter(SVG + 'circle') if c.get('fill') == '#ffffff' and c.get('r') == '5']
heads = {col: sum(1 for p in polys if p.get('fill') == col) for col in ('#d62728', '#2ca02c', '#1f77b4')}
check(all(str(i) in texts for i in range(7)) and 'tool' in texts and any('ur5 at q' in (t or '') for t in texts),
      'ur5 svg: labels 0..6, tool, and a title with q', texts)
check(len(com) == 6, 'ur5 svg: six centre-of-mass signs (six body lines)', len(com))
check(all(v >= 6 for v in heads.values()), 'ur5 svg: red, green and blue arrow heads for the frames', heads)
rc, out, _ = run(['draw', 'robots/planar2.dh', '0.3', '0.4'])
com2 = [c for c in ET.fromstring(out).iter(SVG + 'circle') if c.get('fill') == '#ffffff' and c.get('r') == '5']
check(len(com2) == 2, 'planar2 svg: two centre-of-mass signs', len(com2))

# sizes, --deg, errors
rc, out, _ = run(['draw', 'robots/ur5.dh', 'home', '--size', '300x200'])
r = ET.fromstring(out)
check(rc == 0 and r.get('width') == '300' and r.get('height') == '200', '--size 300x200: the svg is 300 x 200')
a = run(['draw', 'robots/ur5.dh', '--deg', '0', '-90', '90', '-90', '-90', '0'])[1]
b = run(['draw', 'robots/ur5.dh', 'home'])[1]
strip = lambda s: re.sub(r'<title>.*?</title>|<text[^>]*>ur5 at.*?</text>', '', s)
check(strip(a) == strip(b), 'draw --deg 0 -90 90 -90 -90 0 draws home')
rc, out, err = run(['draw', 'robots/ur5.dh'], 'home\nqz\n')
check(rc == 2 and out == '' and 'an svg draws one, --html plays them' in err, 'two records without --html: exit 2', err)
rc, out, err = run(['draw', 'robots/ur5.dh', '1', '2'])
check(rc == 1 and out == '' and err.startswith('command line: expected n = 6 values (q)'), 'draw with 2 of 6 values: exit 1', err)
# extreme but finite values (fixed seed): a well-formed picture every time, the origins inside it
rng = np.random.default_rng(15)
bad = []
for robot, nq in (('robots/ppp.dh', 3), ('robots/ur5.dh', 6), ('robots/stanford.dh', 6), ('robots/fivebar.dh', 2)):
    for _ in range(6):
        q = [repr(float(x)) for x in rng.choice([0, 1e-300, -1e-300, 1e6, -1e6, 1e15, 3.0], size=nq)]
        for view in ('iso', 'all'):
            rc, out, err = run(['draw', robot, '--limits', 'ignore', '--view', view] + q)
            try:
                root, panels = svg_origins(out)
                inside = all(0 <= x <= float(root.get('width')) and 0 <= y <= float(root.get('height'))
                             for p in panels for x, y in p[4].values())
            except ET.ParseError:
                inside = False
            if rc != 0 or not inside or 'nan' in out or 'inf' in out:
                bad.append('%s %s %s: %d %s' % (robot, view, ' '.join(q), rc, err[:100]))
check(not bad, 'draw at extreme finite q (48 pictures): well-formed, origins inside, no nan or inf', '\n'.join(bad))

tmpdir = tempfile.mkdtemp()
slide = os.path.join(tmpdir, 'slide.dh')
with open(slide, 'w') as f:
    f.write('format 1\nrobot slide\nconvention standard\nlink q1 0 0 0\nlink q2 0 0 0\n')
rc, out, err = run(['draw', slide, '1e308', '1e308'])
check(rc == 1 and out == '' and 'record 1: the frames are not finite' in err, 'draw where the frames overflow: exit 1, no svg', err)
shutil.rmtree(tmpdir, ignore_errors=True)
rc, out, err = run(['draw', 'robots/ur5.dh', 'home', '--size', '10'])
check(rc == 2 and '--size needs W or WxH' in err, '--size 10: exit 2', err)

# ---- html: the records of sim, traj-like q qd qdd, plain q, a csv header ----
rc, sim, _ = run(['sim', 'robots/planar2.dh', '1', '0.5', '0', '0', '--time', '0.5', '--every', '50'])
rc, page, err = run(['draw', 'robots/planar2.dh', '--html'], sim)
data = json.loads(re.search(r'<script type="application/json" id="data">(.*?)</script>', page, re.S).group(1))
sim_rows = [list(map(float, l.split())) for l in sim.splitlines()]
check(rc == 0 and len(data['frames']) == len(sim_rows) and [f['t'] for f in data['frames']] == [r[0] for r in sim_rows],
      'draw --html of sim: one frame a record, t from the records (%d)' % len(sim_rows), err)
check('http' not in page.replace('http://www.w3.org', '') and 'src=' not in page and '<link' not in page,
      'the page is self-contained: no network address, no external script or style')
rc, simcsv, _ = run(['sim', 'robots/planar2.dh', '1', '0.5', '0', '0', '--time', '0.5', '--every', '50', '-f', 'csv'])
rc2, page2, err = run(['draw', 'robots/planar2.dh', '--html'], simcsv)
check(rc2 == 0 and page2 == page, 'sim --format csv (a header) gives the same page', err)
qqdqdd = ''.join('%r %r 0 0 0 0\n' % (r[1], r[2]) for r in sim_rows)
rc3, page3, _ = run(['draw', 'robots/planar2.dh', '--html'], qqdqdd)
d3 = json.loads(re.search(r'id="data">(.*?)</script>', page3, re.S).group(1))
check(rc3 == 0 and [f['p'] for f in d3['frames']] == [f['p'] for f in data['frames']] and d3['frames'][0]['t'] is None,
      'q qd qdd records (traj\'s layout) draw the same frames, without t')

chromium = shutil.which('chromium') or shutil.which('chromium-browser')


def read_png(path):
    """RGB rows of an 8-bit non-interlaced PNG (what Chromium writes)."""
    with open(path, 'rb') as f:
        b = f.read()
    pos, idat, w = 8, b'', 0
    while pos < len(b):
        n, kind = struct.unpack('>I4s', b[pos:pos + 8])
        chunk = b[pos + 8:pos + 8 + n]
        if kind == b'IHDR':
            w, h, depth, ctype = struct.unpack('>IIBB', chunk[:10])
        elif kind == b'IDAT':
            idat += chunk
        pos += 12 + n
    ch = {2: 3, 6: 4}[ctype]
    raw = zlib.decompress(idat)
    stride = w * ch
    img = np.zeros((h, stride), dtype=np.int32)
    prev = np.zeros(stride, dtype=np.int32)
    for y in range(h):
        ft = raw[y * (stride + 1)]
        line = np.frombuffer(raw, dtype=np.uint8, count=stride, offset=y * (stride + 1) + 1).astype(np.int32)
        out = np.zeros(stride, dtype=np.int32)
        if ft == 0:
            out = line
        elif ft == 2:
            out = (line + prev) & 255
        else:
            for x in range(stride):
                a = out[x - ch] if x >= ch else 0
                c = prev[x - ch] if x >= ch else 0
                if ft == 1:
                    out[x] = (line[x] + a) & 255
                elif ft == 3:
                    out[x] = (line[x] + (a + prev[x]) // 2) & 255
                else:
                    p = a + prev[x] - c
                    pa, pb, pc = abs(p - a), abs(p - prev[x]), abs(p - c)
                    pr = a if pa <= pb and pa <= pc else prev[x] if pb <= pc else c
                    out[x] = (line[x] + pr) & 255
        img[y] = out
        prev = out
    return img.reshape(h, w, ch)[:, :, :3]


def browse(html_path, frag, what, out_png=None, budget=None):
    tmpd = tempfile.mkdtemp()
    args = [chromium, '--headless', '--no-sandbox', '--disable-gpu', '--user-data-dir=' + tmpd,
            '--enable-logging=stderr', '--v=0', '--hide-scrollbars', '--window-size=700,560']
    args += ['--virtual-time-budget=%d' % budget] if budget else []
    args += ['--screenshot=' + out_png] if what == 'shot' else ['--dump-dom']
    p = subprocess.run(args + ['file://' + html_path + frag], capture_output=True, text=True, timeout=120)
    shutil.rmtree(tmpd, ignore_errors=True)
    return p.returncode, p.stdout, [l for l in p.stderr.splitlines() if ':CONSOLE' in l]


if not chromium:
    for d in ('loads without console messages', 'the slider moves the arm', 'screenshots: not blank, tool at fk'):
        skip('draw --html in headless Chromium: ' + d, 'chromium not installed (apt-get install chromium)')
else:
    tmp = tempfile.mkdtemp()
    path = os.path.join(tmp, 'ur5.html')
    rc, traj, _ = run(['sim', 'robots/ur5.dh', 'home', '0', '0', '0', '0', '0', '0', '--time', '0.6', '--every', '100'])
    rows = [list(map(float, l.split())) for l in traj.splitlines()]
    rc, page, _ = run(['draw', 'robots/ur5.dh', '--html'], traj)
    with open(path, 'w') as f:
        f.write(page)
    data = json.loads(re.search(r'id="data">(.*?)</script>', page, re.S).group(1))
    P = data['panels'][0]
    last = len(rows) - 1
    states, consoles = {}, []
    for k in (0, last):
        rc, dom, cons = browse(path, '#frame=%d' % k, 'dom')
        consoles += cons
        m = re.search(r'<output id="state">frame (\d+) tool ([\d.]+) ([\d.]+)</output>', dom)
        states[k] = (int(m.group(1)), float(m.group(2)), float(m.group(3))) if m else None
    check(not consoles and '<title>ur5: dhsolve draw</title>' in dom,
          'draw --html in headless Chromium: loads without console messages', '\n'.join(consoles))
    want = {}
    for k in (0, last):
        tool = fk_origins('robots/ur5.dh', [repr(x) for x in rows[k][1:7]])[-1]
        want[k] = project(tool, P['view'], P['scale'], P['x0'], P['y0'])
    ok = all(states[k] and states[k][0] == k and abs(states[k][1] - want[k][0]) < 0.006 and abs(states[k][2] - want[k][1]) < 0.006
             for k in (0, last))
    moved = math.hypot(want[0][0] - want[last][0], want[0][1] - want[last][1])
    check(ok and moved > 20, 'the slider (#frame=K) moves the arm: the tool at fk\'s projection at frames 0 and %d, %.0f px apart'
          % (last, moved), '%s %s' % (states, want))
    # without #frame the page plays in the records' time (t steps of 0.1 s here), then stops
    played = {}
    for budget in (350, 5000):
        rc, dom, cons = browse(path, '', 'dom', budget=budget)
        consoles += cons
        m = re.search(r'<button id="play">(\w+)</button>.*?<output id="state">frame (\d+) ', dom, re.S)
        played[budget] = (m.group(1), int(m.group(2))) if m else None
    check(played[350] and played[350][0] == 'pause' and 2 <= played[350][1] <= 4 and played[5000] == ('play', last)
          and not consoles, 'the page plays: at 0.35 s (virtual time) frame 3 and the button says pause; at 5 s the last frame, stopped',
          played)
    shots = {}
    for k in (0, last):
        png = os.path.join(tmp, 'f%d.png' % k)
        rc, _, cons = browse(path, '#frame=%d' % k, 'shot', png)
        shots[k] = read_png(png) if os.path.exists(png) else None
    good = True
    detail = []
    for k in (0, last):
        img = shots[k]
        if img is None:
            good = False
            continue
        inked = int((img.sum(axis=2) < 600).sum())
        # the canvas sits at body margin 8 px + border 1 px; the tool's disc is #e7298a
        x, y = int(round(want[k][0] + 9)), int(round(want[k][1] + 9))
        patch = img[y - 1:y + 2, x - 1:x + 2].reshape(-1, 3)
        magenta = any(abs(int(r) - 0xe7) < 40 and abs(int(g) - 0x29) < 40 and abs(int(b) - 0x8a) < 40 for r, g, b in patch)
        detail.append('frame %d: %d inked px, tool pixel %s' % (k, inked, patch[4]))
        good &= inked > 2000 and magenta
    differ = shots[0] is not None and shots[last] is not None and int((np.abs(shots[0] - shots[last]).sum(axis=2) > 60).sum()) > 200
    check(good and differ, 'screenshots: not blank, the tool\'s marker where fk says, frames 0 and %d differ' % last, '\n'.join(detail))
    shutil.rmtree(tmp, ignore_errors=True)

done()
