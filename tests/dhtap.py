"""dhtap.py - TAP lines and a dhsolve runner for the python tests of draw and the pose forms.

check(ok, desc, detail) prints "ok N - desc" or "not ok N - desc" and the detail as "#"
lines; skip(desc, why) a "# SKIP" line; done() the plan and the exit status.
"""
import os
import subprocess
import sys

DHSOLVE = os.environ.get('DHSOLVE', './dhsolve')
_n = [0, 0]     # tests, failures


def check(ok, desc, detail=''):
    _n[0] += 1
    print('%s %d - %s' % ('ok' if ok else 'not ok', _n[0], desc))
    if not ok:
        _n[1] += 1
        for line in str(detail).splitlines()[:12]:
            print('#   ' + line)
    sys.stdout.flush()


def skip(desc, why):
    _n[0] += 1
    print('ok %d - %s # SKIP %s' % (_n[0], desc, why))


def run(args, stdin=''):
    """dhsolve ARGS with stdin: (status, stdout, stderr)"""
    p = subprocess.run([DHSOLVE] + args, input=stdin, capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def done():
    print('1..%d' % _n[0])
    sys.exit(1 if _n[1] else 0)
