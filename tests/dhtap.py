"""dhtap.py - a dhsolve runner for the python tests of draw and the pose forms, with
tests/tap.py's check, skip and done (the one TAP helper of the python tests).
"""
import os
import subprocess
import sys

import tap
from tap import check, skip  # noqa: F401  (re-exported for the tests)

DHSOLVE = os.environ.get('DHSOLVE', './dhsolve')


def run(args, stdin=''):
    """dhsolve ARGS with stdin: (status, stdout, stderr)"""
    p = subprocess.run([DHSOLVE] + args, input=stdin, capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def done():
    sys.exit(tap.done())
