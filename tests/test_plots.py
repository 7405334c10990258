"""scripts/plot_manipulability.py draws a closed form only over the robot it belongs to.

The choice (closed_form_for) is checked directly; that the closed forms are the robots'
own det J is test_closed_forms.py's part (against dhsolve's rank at random q).  When
matplotlib is installed (make plots), the script runs end to end on small grids and says
what it drew.  TAP."""
import os
import subprocess
import sys
import tempfile

import tap

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import plot_manipulability as pm  # noqa: E402

D = os.path.abspath(os.environ.get("DHSOLVE", os.path.join(ROOT, "dhsolve")))
Q6 = ["q1", "q2", "q3", "q4", "q5", "q6"]

tap.equal(pm.closed_form_for("ur5", Q6, ["q2", "q3"]), "ur5", "ur5 over (q2, q3): its closed form")
tap.equal(pm.closed_form_for("robots/arm6.dh", Q6, ["q2", "q3"]), "arm6", "robots/arm6.dh: arm6's own closed form")
tap.equal(pm.closed_form_for("puma560", Q6, ["q2", "q3"]), None, "puma560: no closed form (not the UR5's)")
tap.equal(pm.closed_form_for("ur10", Q6, ["q2", "q3"]), None, "ur10: no closed form (the UR5's lengths are not its)")
tap.equal(pm.closed_form_for(None, Q6, ["q2", "q3"]), None, "no --robot: no closed form, whatever the joint count")
tap.equal(pm.closed_form_for("ur5", Q6, ["q1", "q2"]), None, "ur5 over (q1, q2): the (q2, q3) curves do not apply")

try:
    import matplotlib  # noqa: F401
    have_mpl = True
except ImportError:
    have_mpl = False
runs = [("ur5", "home", ["--robot", "ur5"], "closed form of ur5"),
        ("arm6", "0 0 0 0 90 0", ["--robot", "arm6"], "closed form of arm6"),
        ("puma560", "0 0 0 0 45 0", ["--robot", "robots/puma560.dh"], "the scan's rank-drop outline"),
        ("arm6", "0 0 0 0 90 0", [], "the scan's rank-drop outline")]
with tempfile.TemporaryDirectory() as tmp:
    for robot, base, opts, want in runs:
        desc = f"plot {robot} {' '.join(opts) or '(no --robot)'}: draws {want}"
        if not have_mpl:
            tap.skip(desc, "matplotlib is not installed (make plots installs it)")
            continue
        png = os.path.join(tmp, robot + ".png")
        scan = subprocess.run(f"{D} scan robots/{robot}.dh {base} --range q2=-180:180 --range q3=-180:180 "
                              "--grid 31 --deg --tol 1e-3 --limits ignore --format csv", shell=True, cwd=ROOT,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        r = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "plot_manipulability.py"), "-o", png]
                           + opts, input=scan.stdout, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True)
        magic = open(png, "rb").read(8) if os.path.exists(png) else b""
        tap.check(r.returncode == 0 and r.stderr.strip() == f"wrote {png} ({want})" and magic == b"\x89PNG\r\n\x1a\n",
                  desc, r.stderr)
sys.exit(tap.done())
