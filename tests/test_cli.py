"""The command line: help, version, formats, stdout/stderr discipline, options (install: test_install.sh).

Values asserted here come from the definitions (T of a rotation about z, the straight
planar arm), from the other output formats of the same run, or from the exit-status table
of dhsolve(1)."""
import json
import math
import os
import subprocess
import sys
import tempfile

import tap
from tap import check

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.abspath(os.environ.get("DHSOLVE", os.path.join(ROOT, "dhsolve")))


def run(args, stdin=None, env=None):
    return subprocess.run([BIN] + args, input=stdin, cwd=ROOT, env=env,
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


r = run(["--help"])
check(r.returncode == 0 and r.stdout.startswith("usage: dhsolve") and r.stderr == "",
      "--help: usage on stdout, exit 0")
for verb in ["info", "fk", "jac", "rank"]:
    check(f"  {verb} " in r.stdout, f"--help lists {verb}")
r = run(["--version"])
check(r.returncode == 0 and r.stdout.startswith("dhsolve "), "--version")
r = run([])
check(r.returncode == 2 and r.stdout == "" and "missing VERB" in r.stderr and "--help" in r.stderr,
      "no arguments: usage error, exit 2, hint")
r = run(["fly", "robots/ur5.dh"])
check(r.returncode == 2 and "unknown verb 'fly'" in r.stderr, "unknown verb: exit 2")
r = run(["fk", "robots/ur5.dh", "--bogus"])
check(r.returncode == 2 and "unknown option '--bogus'" in r.stderr, "unknown option: exit 2")
r = run(["fk", "robots/ur5.dh", "--all", "--frame", "tool"])
check(r.returncode == 2 and "--frame applies to jac and rank only" in r.stderr, "option that does not apply: exit 2")
r = run(["fk", "robots/ur5.dh", "--format"])
check(r.returncode == 2 and "needs a value" in r.stderr, "option without its value: exit 2")
r = run(["fk", "robots/no-such.dh", "0"])
check(r.returncode == 2 and r.stdout == "" and "No such file" in r.stderr, "missing robot file: exit 2")

# planar2, straight along x: T = translation (1.8, 0, 0)
want = [1, 0, 0, 1.8, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
r = run(["fk", "robots/planar2.dh", "0", "0"])
check(r.returncode == 0 and [float(x) for x in r.stdout.split()] == want, "fk plain: straight planar arm")

# one stream, four formats, the same numbers
qs = "0.1 0.2 0.3 0.4 0.5 0.6\n-1 0.5 2 -0.3 1.1 3\n0,0,0,0,0,0\n"
plain = run(["fk", "robots/ur5.dh", "--format", "plain"], qs).stdout.splitlines()
csv = run(["fk", "robots/ur5.dh", "--format", "csv"], qs).stdout.splitlines()
js = run(["fk", "robots/ur5.dh", "--format", "json"], qs).stdout.splitlines()
check(len(plain) == 3 and len(csv) == 4 and len(js) == 3, "one output record per input record (csv: one header)")
check(csv[0] == ",".join(f"T{i}{j}" for i in range(1, 5) for j in range(1, 5)), "csv header T11..T44")
same = True
for p, c, j in zip(plain, csv[1:], js):
    pv = [float(x) for x in p.split()]
    cv = [float(x) for x in c.split(",")]
    jv = [x for row in json.loads(j)["T"] for x in row]
    same = same and pv == cv == jv
check(same, "plain, csv and json carry identical numbers")
check(all(repr(float(x)) == x or float(x) == int(float(x)) for x in plain[1].split()),
      "numbers are the shortest round-trip form")

# the rotation about z of a one-joint arm at q: [[c,-s],[s,c]] exactly as cos/sin give them
with tempfile.NamedTemporaryFile("w", suffix=".dh", delete=False) as f:
    f.write("robot rz\nconvention standard\nlink 0 0 0 q1\nconfig quarter 0.7\n")
    rz = f.name
r = run(["fk", rz, "0.7"])
v = [float(x) for x in r.stdout.split()]
check(v[0] == math.cos(0.7) and v[1] == -math.sin(0.7) and v[4] == math.sin(0.7), "fk: bit-exact cos/sin of a z rotation")
check(run(["fk", rz, "quarter"]).stdout == r.stdout, "a configuration name stands for its values")
check(run(["fk", rz, "--deg", str(math.degrees(0.7))]).stdout.split()[0] == r.stdout.split()[0], "--deg")
os.unlink(rz)

# --all: 16 numbers per link frame, then the tool
r = run(["fk", "robots/fivebar.dh", "0.4", "1.2", "--all", "--format", "json"])
o = json.loads(r.stdout)
check(len(o["frames"]) == 4 and len(o["T"]) == 4, "fk --all json: every frame of both chains and the tool")
r = run(["fk", "robots/fivebar.dh", "0.4", "1.2", "--all"])
check(len(r.stdout.split()) == 16 * 5, "fk --all plain: 16 per frame")

# jac and rank
r = run(["jac", "robots/planar2.dh", "0", "0", "--format", "json"])
J = json.loads(r.stdout)["J"]
check(J == [[0, 0], [1.8, 0.8], [0, 0], [0, 0], [0, 0], [1, 1]], "jac: straight planar arm", J)
r = run(["rank", "robots/planar2.dh", "0.5", "0", "--format", "json"])
o = json.loads(r.stdout)
check(o["rank"] == 1 and o["full"] == 2 and o["singular"] is True and o["task"] == "x y", "rank planar2 straight: 1 of 2 on x y")
check(abs(abs(o["lost"][0][0]) - math.cos(0.5)) < 1e-12 and abs(abs(o["lost"][0][1]) - math.sin(0.5)) < 1e-12,
      "rank: the lost direction of the straight arm is along the arm", o["lost"])
r = run(["rank", "robots/planar2.dh", "0.5", "0", "--task", "x,y,z,rx,ry,rz", "--format", "json"])
o = json.loads(r.stdout)
check(o["rank"] == 2 and o["full"] == 2 and not o["singular"], "rank --task all six rows: the planar arm can still turn")
r = run(["rank", "robots/ur5.dh", "0.3", "-1.2", "1", "0.4", "0", "0.7"])
f = r.stdout.split()
check(f[:3] == ["5", "6", "1"], "rank plain: rank full singular first", r.stdout)
r = run(["rank", "robots/ur5.dh", "0.3", "-1.2", "1", "0.4", "0.2", "0.7", "--format", "json"])
check(json.loads(r.stdout)["rank"] == 6, "UR5 regular configuration: rank 6")

# the class of a six-joint arm's singularity: det J = a2 a3 s3 s5 (a2 c2 + a3 c23 + d5 s234)
for q, want in [("0.3 -1.2 1 0.4 0 0.7", "wrist"), ("0.3 -1.2 0 0.4 0.5 0.7", "elbow"),
                ("0.3 -1.2 1 0.4 0.5 0.7", "none")]:
    o = json.loads(run(["rank", "robots/ur5.dh", *q.split(), "--format", "json"]).stdout)
    check(o["singularity"] == want, f"rank names the UR5's singularity at q = ({q}): {want}", o["singularity"])
# shoulder: solve a2 c2 + a3 c23 + d5 s234 = 0 for q2 at q3 = 1, q4 = 0.4
a2, a3, d5 = -0.425, -0.39225, 0.09465
f = lambda q2: a2 * math.cos(q2) + a3 * math.cos(q2 + 1) + d5 * math.sin(q2 + 1.4)
lo, hi = 0.0, 3.0
for _ in range(200):
    mid = (lo + hi) / 2
    lo, hi = (lo, mid) if f(lo) * f(mid) <= 0 else (mid, hi)
o = json.loads(run(["rank", "robots/ur5.dh", "0.3", repr(lo), "1", "0.4", "0.5", "0.7", "--format", "json", "--tol", "1e-8"]).stdout)
check(o["rank"] == 5 and o["singularity"] == "shoulder", "rank names the UR5's shoulder singularity", o)

# id: the Lagrangian path (D qdd + C qd + g from numeric derivatives) agrees with newton-euler
rec = "0.1 0.2 0.3 0.4 0.5 0.6 1 -2 0.5 3 -1 2 0.3 0.2 -0.1 1 2 -3\n-1 0.5 2 -0.3 1.1 3 0 0 0 0 0 0 0 0 0 0 0 0\n"
for robot in ["ur5", "puma560", "arm6"]:
    ne = [[float(x) for x in l.split()] for l in run(["id", f"robots/{robot}.dh"], rec).stdout.splitlines()]
    la = [[float(x) for x in l.split()] for l in run(["id", f"robots/{robot}.dh", "--method", "lagrange"], rec).stdout.splitlines()]
    err = max(abs(a - b) / max(1, max(abs(x) for x in r1)) for r1, r2 in zip(ne, la) for a, b in zip(r1, r2))
    check(len(ne) == len(la) == 2 and err < 1e-9, f"id {robot}: --method lagrange = newton-euler (1e-9 rel, got {err:.1e})")

# --keep-going: the bad line is reported, the good ones all come out
r = run(["fk", "robots/planar2.dh", "--keep-going"], "0 0\nx\n0 0\n")
check(r.returncode == 1 and len(r.stdout.splitlines()) == 2 and "<stdin>:2:" in r.stderr, "--keep-going")

# a run verb's bad record names its line as the stream does, after the records before it
r = run(["sim", "robots/planar2.dh", "--torque", "-", "--steps", "5"], "0 0 0 0\n1 2\nx\n")
check(r.returncode == 1 and r.stderr == "<stdin>:3: not a number or a configuration of planar2: 'x'\n"
      and len(r.stdout.splitlines()) == 2, "sim: a bad torque record is <stdin>:LINE, exit 1", r.stderr)

# command-line values are never cut, whatever their length (fk, sim and scan share the join)
z = "0." + "0" * 5000
for args in (["fk", "robots/planar2.dh"], ["sim", "robots/planar2.dh", "--steps", "2"],
             ["scan", "robots/planar2.dh", "--range", "q1=0:1", "--grid", "2"]):
    nv = 4 if args[0] == "sim" else 2
    long = run(args + [z] + ["0.5"] * (nv - 1))
    short = run(args + ["0"] + ["0.5"] * (nv - 1))
    check(long.returncode == 0 and long.stdout == short.stdout and long.stdout != "",
          f"{args[0]}: a 5000-character value on the command line reads whole", long.stderr)

# output errors
r = subprocess.run(f"{BIN} fk robots/ur5.dh qz > /dev/full", shell=True, cwd=ROOT,
                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
check(r.returncode == 2 and "write error" in r.stderr, "write to a full disk: exit 2")
r = subprocess.run(f"yes 0.1 0.2 0.3 0.4 0.5 0.6 | head -200000 | {BIN} fk robots/ur5.dh | head -1",
                   shell=True, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
check(len(r.stdout.splitlines()) == 1 and r.stderr == "", "a reader that leaves early ends dhsolve quietly")
# ---- issue 17: whole records on every stop, errors named for what they are ----
import resource
import signal
import time

TMPD = tempfile.mkdtemp(prefix="dhcli.")


def robot_file(name, text):
    path = os.path.join(TMPD, name + ".dh")
    with open(path, "w") as f:
        f.write(text)
    return path


def whole_lines(text, fields):
    """every line complete: ends in a newline, each with the count of numbers of a record"""
    return text.endswith("\n") and all(len(l.split()) == fields for l in text.splitlines())


# F3: SIGINT or SIGTERM finishes the record in hand, writes every finished one, exits 128+N
for sig, want in ((signal.SIGINT, 130), (signal.SIGTERM, 143)):
    with tempfile.TemporaryFile("w+") as out:
        p = subprocess.Popen([BIN, "sim", "robots/planar2.dh", "0.1", "0.2", "0", "0", "--time", "1e9"],
                             cwd=ROOT, stdout=out, stderr=subprocess.PIPE, text=True)
        # running (records on their way) before the signal, however loaded the machine
        for _ in range(200):
            if os.fstat(out.fileno()).st_size > 0:
                break
            time.sleep(0.05)
        time.sleep(0.2)
        p.send_signal(sig)
        err = p.communicate()[1]
        out.seek(0)
        text = out.read()
    check(p.returncode == want and text != "" and whole_lines(text, 7) and err == "",
          f"sim stopped by {sig.name}: whole records only, exit {want}", (p.returncode, text[-80:], err))
# a stream waiting for input stops at once, its finished records written
p = subprocess.Popen([BIN, "fk", "robots/planar2.dh"], cwd=ROOT, stdin=subprocess.PIPE,
                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
p.stdin.write("0 0\n0.1 0.2\n")
p.stdin.flush()
import select
got = p.stdout.readline() + p.stdout.readline() if select.select([p.stdout], [], [], 10)[0] else ""
p.send_signal(signal.SIGTERM)
try:
    o, e = p.communicate(timeout=5)
except subprocess.TimeoutExpired:
    p.kill()
    o, e = p.communicate()
check(p.returncode == 143 and whole_lines(got, 16) and len(got.splitlines()) == 2 and o == "" and e == "",
      "fk waiting on stdin: both records out, SIGTERM ends it at once with 143", (p.returncode, got, o, e))

# a stop while stdout is blocked (a reader that does not read) ends at once, not on the next read
rfd, wfd = os.pipe()
p = subprocess.Popen([BIN, "sim", "robots/planar2.dh", "0.1", "0.2", "0", "0", "--time", "1e9"], cwd=ROOT,
                     stdout=wfd, stderr=subprocess.PIPE)
os.close(wfd)
select.select([rfd], [], [], 10)     # running, then left to fill the pipe and block
time.sleep(0.5)
p.send_signal(signal.SIGTERM)
try:
    err = p.communicate(timeout=5)[1]
except subprocess.TimeoutExpired:
    p.kill()
    err = p.communicate()[1]
os.close(rfd)
check(p.returncode == 143 and err == b"", "sim blocked on a full pipe: SIGTERM ends it, exit 143", (p.returncode, err))

# a stream writes its answers while it waits for more input (a live pipe needs no --unbuffered)
p = subprocess.Popen([BIN, "fk", "robots/planar2.dh"], cwd=ROOT, stdin=subprocess.PIPE,
                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
p.stdin.write("0 0\n")
p.stdin.flush()
ready = select.select([p.stdout], [], [], 5)[0]
line = p.stdout.readline() if ready else ""
p.stdin.close()
p.stdout.read()
p.wait()
check(line.split()[:4] == ["1", "0", "0", "1.8"], "fk: the answer comes out while stdin stays open", line)

# F6: a bad --torque says what is wrong with it, whatever stdout is
r = run(["sim", "robots/planar2.dh", "0", "0", "0", "0", "--torque", "1"])
check(r.returncode == 2 and r.stderr == "dhsolve: --torque: expected 2 values, got 1\n",
      "sim: a bad --torque is named (no stale 'Inappropriate ioctl')", r.stderr)

# F8: run verbs make the stream's non-finite check: no inf or nan in the output, exit 1
heavy = robot_file("heavy", "format 1\nrobot heavy\nconvention standard\ngravity 0 0 -9.81\n"
                   "link q1 0 0 0\nbody 1 1e307 0 0 0 0 0 0 0 0 0\n")
r = run(["sim", heavy, "0", "0", "--time", "2", "--every", "200"])
check(r.returncode == 1 and "inf" not in r.stdout and "nan" not in r.stdout and
      r.stderr == "t = 0.6: energy is not finite: the robot's numbers overflow a double here\n",
      "sim: an energy that overflows is a bad record, not inf in the output", r.stdout + r.stderr)
far = robot_file("far", "format 1\nrobot far\nconvention standard\nlink q1+1e308 0 0 0\nlink q2+1e308 0 0 0\n")
r = run(["scan", far, "0", "0"])
check(r.returncode == 1 and r.stdout == "" and
      r.stderr == "sample 1: p is not finite: the robot's numbers overflow a double here\n",
      "scan: a tool position that overflows is a bad record", r.stdout + r.stderr)


# F12: a file that cannot grow (RLIMIT_FSIZE, EFBIG; SIGXFSZ ignored) is cut back to whole records
def small_file_limit(limit):
    def f():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return f


recs = "".join(f"0.{k} 0.2 0.3 0.4 0.5 0.6\n" for k in range(1, 10)) * 300
full = run(["fk", "robots/ur5.dh"], recs).stdout
with tempfile.TemporaryFile("w+") as out:
    p = subprocess.run([BIN, "fk", "robots/ur5.dh"], input=recs, cwd=ROOT, stdout=out, stderr=subprocess.PIPE,
                       text=True, preexec_fn=small_file_limit(100000))
    out.seek(0)
    text = out.read()
check(p.returncode == 2 and p.stderr == "dhsolve: write error: File too large\n" and 0 < len(text) <= 100000
      and whole_lines(text, 16) and full.startswith(text),
      "a write that fails mid-record (EFBIG) leaves the file at the last whole record", (p.stderr, len(text), text[-60:]))



def sh(cmd):
    """a shell command's result; a hang is killed after 10 s and reads as status -9"""
    try:
        return subprocess.run(cmd, shell=True, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True, timeout=10)
    except subprocess.TimeoutExpired:
        return subprocess.CompletedProcess(cmd, -9, "", "(killed after 10 s)")


# F13: closed standard descriptors are not taken by LCM's pipe; a closed stdout is still a write error
r = sh(f"exec {BIN} fk robots/planar2.dh 0 0 --lcm memq:// <&- >&-")
check(r.returncode == 2 and r.stderr == "dhsolve: write error: Bad file descriptor\n",
      "stdin and stdout closed with --lcm: write error, not output into LCM's pipe", r.stderr)
r = sh(f"exec {BIN} fk robots/planar2.dh --lcm memq:// <&-")
check(r.returncode == 2 and r.stdout == "" and r.stderr == "dhsolve: <stdin>: read error: Bad file descriptor\n",
      "stdin closed with --lcm: a read error, not a hang on LCM's pipe", r.stderr)

# F16: text info prints an expression of any length
terms = " + ".join(f"1.2345678901234567*q{k}" for k in range(1, 9))
longx = robot_file("longx", "format 1\nrobot longx\nconvention standard\n" +
                   "".join(f"link 0 0.1 0 q{k}\n" for k in range(1, 9)) + f"link 0 0.1 0 {terms}\n")
r = run(["info", longx, "-f", "plain"])
check(r.returncode == 0 and len(terms) > 180 and f" {terms}\n" in r.stdout,
      "info: a 189-character joint expression prints whole", r.stdout[-400:])

# F18: --help and --version to a full disk are write errors; a huge quaternion is no zero;
# out of memory while composing a record says so
for a in (["--help"], ["--version"]):
    r = sh(f"{BIN} {a[0]} > /dev/full")
    check(r.returncode == 2 and r.stderr == "dhsolve: write error: No space left on device\n",
          f"{a[0]} to a full disk: write error, exit 2", r.stderr)
unit = run(["ik", "robots/ur5.dh", "--pose", "quat", "0.3", "0.1", "0.2", "1", "0", "0", "0"])
huge = run(["ik", "robots/ur5.dh", "--pose", "quat", "0.3", "0.1", "0.2", "1e300", "0", "0", "0"])
check(huge.returncode == 0 and huge.stdout == unit.stdout and unit.stdout != "",
      "ik: a quaternion of 1e300 is the same rotation as 1, not 'zero'", huge.stderr)
big = robot_file("big128", "format 1\nrobot big128\nconvention standard\n" +
                 "".join(f"link 0 0.01 0 q{k}\n" for k in range(1, 129)) +
                 "".join(f"body {k} 1 0 0 0 0.01 0.01 0.01 0 0 0\n" for k in range(1, 129)))
rec = " ".join(["0.1"] * 256)


def as_limit(limit):
    return lambda: resource.setrlimit(resource.RLIMIT_AS, (limit, limit))


seen = set()
# an address-sanitizer build reserves terabytes of address space: RLIMIT_AS cannot test it
for mb in (range(40, 400, 8) if not BIN.endswith("-san") else []):
    p = subprocess.run([BIN, "dyn", big, "--christoffel", "--limits", "ignore"], input=rec + "\n", cwd=ROOT,
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, preexec_fn=as_limit(mb << 20))
    seen.add(p.stderr.strip())
    if p.returncode == 0:
        break
if BIN.endswith("-san"):
    tap.skip("out of memory while composing a record", "RLIMIT_AS under the address sanitizer")
else:
    check("dhsolve: out of memory" in seen and not any("write error" in x for x in seen),
          "out of memory while composing a record is 'out of memory', not a write error", seen)
# ---- streams (issue 10 item 12): --echo, a csv header in the input, --deg out ----
fk = run(["fk", "robots/planar2.dh", "0.1", "0.2"]).stdout
r = run(["fk", "robots/planar2.dh", "0.1", "0.2", "--echo"])
check(r.returncode == 0 and r.stdout == "0.1 0.2 " + fk, "--echo plain: the input numbers, then the answer's", r.stdout)
r = run(["fd", "robots/planar2.dh", "--echo", "-f", "csv"], "0.1 0.2 0.3 0.4 1 2\n")
lines = r.stdout.splitlines() + ["", ""]
check(lines[0].split(",")[:7] == ["q1", "q2", "qd1", "qd2", "tau1", "tau2", "qdd1"] and
      lines[1].split(",")[:6] == ["0.1", "0.2", "0.3", "0.4", "1", "2"],
      "--echo csv: input columns named by the verb's record (fd: q qd tau) first", r.stdout)
r = run(["dyn", "robots/planar2.dh", "--echo", "-f", "json", "--deg", "30", "60", "1", "2"])
o = json.loads(r.stdout or "{}")
plain_dyn = json.loads(run(["dyn", "robots/planar2.dh", "-f", "json", "--deg", "30", "60", "1", "2"]).stdout)
check(list(o)[:1] == ["in"] and o["in"] == {"q": [30, 60], "qd": [1, 2]} and {k: v for k, v in o.items() if k != "in"} == plain_dyn,
      "--echo json: an 'in' object of the input as typed, then the answer's keys", r.stdout)
r = run(["ik", "robots/planar2.dh", "--echo", "1", "0", "0", "1"])
check(r.returncode == 2 and "--echo applies to fk, jac, rank, dyn, id and fd only" in r.stderr,
      "--echo on ik: a usage error naming the verbs it applies to", r.stderr)
rows = "0.1,0.2\n0.3,0.4\n"
want = run(["jac", "robots/planar2.dh"], rows).stdout
for header in ["q1,q2\n", "\n# from pandas\nq1,q2\n", "t q1 q2\n"]:
    r = run(["jac", "robots/planar2.dh"], header + rows)
    check(r.returncode == 0 and r.stdout == want and r.stderr == "", f"a csv header line {header.strip()!r} is skipped", r.stderr)
r = run(["jac", "robots/planar2.dh"], "h9\n0.1,0.2\n")
check(r.returncode == 1 and r.stderr == "<stdin>:1: not a number or a configuration of planar2: 'h9'\n",
      "a mistyped first record (no q1 among its names) is still an error", r.stderr)
r = run(["ik", "robots/planar2.dh"], run(["fk", "robots/planar2.dh", "-f", "csv", "0.1", "0.2"]).stdout)
check(r.returncode == 0 and r.stdout.split()[2] == "1", "fk's csv (header T11,...) reads into ik", r.stdout + r.stderr)
r = run(["jac", "robots/planar2.dh"], "0.1,0.2\nq1,q2\n")
check(r.returncode == 1 and "<stdin>:2: not a number or a configuration" in r.stderr,
      "only the first line can be a header: a later one is a bad record", r.stderr)
r = run(["fk", "robots/ur5.dh"], "home\n")
check(r.returncode == 0 and r.stdout == run(["fk", "robots/ur5.dh", "home"]).stdout,
      "a configuration name as the first line is a record, not a header")
# --deg also for the joint values a verb prints
rad = [float(x) for x in run(["ik", "robots/planar2.dh", "--pose", "position", "1", "0.5", "0"]).stdout.split()]
deg = [float(x) for x in run(["ik", "robots/planar2.dh", "--pose", "position", "1", "0.5", "0", "--deg"]).stdout.split()]
check(all(abs(d - math.degrees(a)) < 1e-9 for a, d in zip(rad[:2], deg[:2])) and deg[2:] == rad[2:],
      "ik --deg: q out in degrees, the rest as it was", (rad, deg))
sr = [float(x) for x in run(["sim", "robots/planar2.dh", "0.5", "0.2", "0.1", "0", "--steps", "3"]).stdout.split()]
sd = [float(x) for x in run(["sim", "robots/planar2.dh", *[repr(math.degrees(x)) for x in (0.5, 0.2, 0.1, 0)],
                             "--steps", "3", "--deg"]).stdout.split()]
check(len(sr) == len(sd) == 28 and all(abs(sd[7 * k + i] - math.degrees(sr[7 * k + i])) < 1e-9 for k in range(4) for i in range(1, 5))
      and all(abs(sd[7 * k + i] - sr[7 * k + i]) < 1e-9 for k in range(4) for i in (0, 5, 6)),
      "sim --deg: q and qd in degrees; t, energy, drift as they were")
r = run(["scan", "robots/planar2.dh", "--range", "q1=0:90", "--range", "q2=45", "--grid", "3", "--deg"])
check([l.split()[:2] for l in r.stdout.splitlines()] == [["0", "45"], ["45", "45"], ["90", "45"]],
      "scan --deg: q in degrees", r.stdout)

# the first revolute value beyond a turn without --deg: one warning a stream, output unchanged
r = run(["rank", "robots/arm6.dh", "10", "20", "30", "40", "0", "60"])
q = [repr(x) for x in (10.0, 20.0, 30.0, 40.0, 0.0, 60.0)]
check(r.returncode == 0 and r.stderr == "command line: warning: q1 = 10 looks like degrees; add --deg\n" and
      r.stdout == run(["rank", "robots/arm6.dh", "--limits", "ignore"], " ".join(q) + "\n").stdout,
      "rank in degrees without --deg: a warning, the output as it was", r.stderr)
r = run(["fk", "robots/planar2.dh"], "0 0\n0 90\n45 0\n")
check(r.returncode == 0 and r.stderr == "<stdin>:2: warning: q2 = 90 looks like degrees; add --deg\n"
      and len(r.stdout.splitlines()) == 3, "a stream warns once, at its first such record", r.stderr)
r = run(["sim", "robots/planar2.dh", "30", "60", "0", "0", "--steps", "1"])
check(r.returncode == 0 and r.stderr == "command line: warning: q1 = 30 looks like degrees; add --deg\n",
      "sim: the same warning for its initial state", r.stderr)
r = run(["scan", "robots/planar2.dh", "0", "400", "--range", "q1=0:1", "--grid", "2"])
check(r.returncode == 0 and r.stderr == "command line: warning: q2 = 400 looks like degrees; add --deg\n",
      "scan: the same warning for its values", r.stderr)
r = run(["sim", "robots/planar2.dh", "--steps", "1"], "q1,q2,qd1,qd2\n0.1 0.2 0 0\n")
check(r.returncode == 0 and r.stdout == run(["sim", "robots/planar2.dh", "--steps", "1"], "0.1 0.2 0 0\n").stdout,
      "sim: a csv header before the initial state is skipped", r.stderr)
r = run(["sim", "robots/planar2.dh", "0", "0", "0", "0", "--torque", "-"], "tau1,tau2\n1 2\n")
check(r.returncode == 0 and len(r.stdout.splitlines()) == 2, "sim --torque -: a csv header before the torques is skipped", r.stderr)
check(run(["fk", "robots/planar2.dh", "--deg", "0", "90"]).stderr == "" and
      run(["fk", "robots/ppp.dh", "0", "0", "30"]).stderr == "",
      "no warning with --deg, nor for a prismatic coordinate")

# info in every format: pretty and plain the text, json one object, csv the DH table
text = run(["info", "robots/ur5.dh", "-f", "plain"]).stdout
r = run(["info", "robots/ur5.dh", "-f", "csv"])
rows = r.stdout.splitlines()
js = json.loads(run(["info", "robots/ur5.dh", "-f", "json"]).stdout)
check(run(["info", "robots/ur5.dh", "-f", "pretty"]).stdout == text and text.startswith("robot       ur5\n"),
      "info pretty and plain: the same text tables")
check(rows[0] == "link,chain,type,d,a,alpha,theta,joint,mass,com_x,com_y,com_z" and len(rows) == 1 + len(js["links"])
      and all(float(l.split(",")[4]) == js["links"][i]["a"] and float(l.split(",")[5]) == js["links"][i]["alpha"]
              and l.split(",")[7] == f"q{i + 1}" for i, l in enumerate(rows[1:])),
      "info csv: one row a link with json's numbers and the joint expression", r.stdout)

# records take constant expressions (pi, + - * /, parentheses); a negative one is a value,
# never an option; a bad one is named with its line and column
def test_record_expressions():
    r = run(["fk", "robots/ur5.dh", "0", "-pi/2", "0", "0", "0", "0"])
    check(r.returncode == 0 and r.stderr == "" and
          r.stdout == run(["fk", "robots/ur5.dh", "0", repr(-math.pi / 2), "0", "0", "0", "0"]).stdout,
          "fk ur5 0 -pi/2 0 0 0 0: the same as the number", r.stderr)
    exprs = "pi/2 -pi/4\n2*pi/3,(1+1)*0.25\n-(pi)  --1\n"
    nums = "%r %r\n%r 0.5\n%r 1\n" % (math.pi / 2, -math.pi / 4, 2 * math.pi / 3, -math.pi)
    a, b = run(["fk", "robots/planar2.dh"], exprs), run(["fk", "robots/planar2.dh"], nums)
    check(a.returncode == 0 and a.stdout == b.stdout and len(a.stdout.splitlines()) == 3,
          "stdin records: pi/2 -pi/4 2*pi/3 (1+1)*0.25 -(pi) read as their numbers", a.stderr)
    r = run(["fk", "robots/planar2.dh"], "0 0\n0 0\npi/ 0\n")
    check(r.returncode == 1 and len(r.stdout.splitlines()) == 2 and
          r.stderr == "<stdin>:3: bad value 'pi/': expected a number, pi or '(' at column 4\n",
          "a bad expression names its line, token and column", r.stderr)
    r = run(["fk", "robots/planar2.dh", "-pi/", "0"])
    check(r.returncode == 1 and
          r.stderr == "command line: bad value '-pi/': expected a number, pi or '(' at column 5\n",
          "-pi/ on the command line is a bad value, not an unknown option", r.stderr)
    r = run(["fk", "robots/planar2.dh", "2pi", "0"])
    check(r.returncode == 1 and "bad value '2pi': a product needs '*' (2*pi)" in r.stderr,
          "2pi: the product needs '*'", r.stderr)
    # with --deg an expression is in degrees, as a number is
    a, b = run(["fk", "robots/planar2.dh", "--deg", "45*2", "-(30+15)"]), run(["fk", "robots/planar2.dh", "--deg", "90", "-45"])
    check(a.returncode == 0 and a.stdout == b.stdout, "--deg: 45*2 -(30+15) is 90 -45 degrees", a.stderr)


test_record_expressions()


# Christoffel symbols as the textbook names them: csv c_i_j_k 1-based (the json array
# christoffel[i][j][k] 0-based), pretty one symmetric matrix [c_ijk]_ij per equation k
def test_christoffel_names():
    args = ["dyn", "robots/planar2-remote.dh", "--christoffel", "0.3", "1.1", "0.5", "-0.2"]
    c = json.loads(run(args + ["-f", "json"]).stdout)["christoffel"]
    head, row = run(args + ["-f", "csv"]).stdout.splitlines()
    csv = dict(zip(head.split(","), map(float, row.split(","))))
    names = [k for k in head.split(",") if k.startswith("c_")]
    check(names == ["c_%d_%d_%d" % (i, j, k) for i in (1, 2) for j in (1, 2) for k in (1, 2)] and
          all(csv["c_%d_%d_%d" % (i + 1, j + 1, k + 1)] == c[i][j][k]
              for i in range(2) for j in range(2) for k in range(2)),
          "csv: c_1_1_1 ... c_2_2_2 (k fastest) are json christoffel[i][j][k], 1-based", head)
    # the remotely driven arm: only c_112 = -c_221 (Spong) are non-zero
    check(csv.get("c_1_1_2", 0) > 0.1 and csv.get("c_2_2_1") == -csv["c_1_1_2"] and
          sum(v != 0 for k, v in csv.items() if k.startswith("c_")) == 2,
          "planar2-remote: c_1_1_2 = -c_2_2_1, the rest 0", row)
    pretty = run(args + ["-f", "pretty"]).stdout.split("c_ij")[1:]
    mats = [[[float(x) for x in line.split()] for line in b.splitlines()[1:3]] for b in pretty]
    check(len(pretty) == 2 and pretty[0].startswith("1 =\n") and pretty[1].startswith("2 =\n") and
          all(abs(mats[k][i][j] - c[i][j][k]) <= 1e-6 for i in range(2) for j in range(2) for k in range(2)),
          "pretty: c_ij1, c_ij2: rows i, columns j of equation k", pretty)


test_christoffel_names()


# ik says which task rows it solved (json and pretty "task"), and warns once a stream when
# the target holds rows it leaves out, unless --task chose them
def test_ik_task_rows():
    poses = run(["fk", "robots/planar2.dh"], "0.3 0.5\n-0.2 1\n0.1 0.1\n").stdout
    r = run(["ik", "robots/planar2.dh", "-f", "json"], poses)
    out = [json.loads(x) for x in r.stdout.splitlines()]
    warn = ("dhsolve: ik: warning: planar2 solves only the task rows x y; the target's z rx ry rz "
            "are not matched (--task chooses the rows and silences this)\n")
    check(r.returncode == 0 and len(out) == 3 and all(o.get("task") == "x y" and o["ok"] for o in out)
          and r.stderr == warn, "ik planar2: task \"x y\" in every answer, one warning a stream", r.stderr)
    r = run(["ik", "robots/planar2.dh", "--task", "x,y", "-f", "json"], poses)
    check(r.returncode == 0 and r.stderr == "" and json.loads(r.stdout.splitlines()[0]).get("task") == "x y",
          "ik planar2 --task x,y: the rows chosen, no warning", r.stderr)
    r = run(["ik", "robots/planar2.dh", "--pose", "position", "-f", "pretty"], "1.7 0.3 0\n")
    check(r.returncode == 0 and "task = x y\n" in r.stdout and r.stderr == "",
          "ik planar2 --pose position: pretty task, no warning (the position was asked for)", r.stderr)
    r = run(["ik", "robots/ppp.dh", "-f", "json"], run(["fk", "robots/ppp.dh", "0.1", "0.2", "0.3"]).stdout)
    check(r.returncode == 0 and json.loads(r.stdout).get("task") == "x y z" and
          r.stderr == "dhsolve: ik: warning: ppp solves only the task rows x y z; the target's rx ry rz are "
          "not matched (--task chooses the rows and silences this)\n",
          "ik ppp (three joints): task x y z, orientation not matched, said", r.stderr)
    r = run(["ik", "robots/ur5.dh", "-f", "json"], run(["fk", "robots/ur5.dh", "qz"]).stdout)
    check(r.returncode == 0 and r.stderr == "" and json.loads(r.stdout).get("task") == "x y z rx ry rz",
          "ik ur5: all six task rows, no warning", r.stderr)
    r = run(["ik", "robots/ur5.dh", "-f", "plain"], run(["fk", "robots/ur5.dh", "qz"]).stdout)
    check(len(r.stdout.split()) == 6 + 3, "ik plain: q ok residual iterations only (task is no number)", r.stdout)


test_ik_task_rows()
# a constant expression under --deg is in degrees: said once a stream, output unchanged
r = run(["fk", "robots/planar2.dh", "--deg"], "pi/2 0\n0 pi\n")
check(r.returncode == 0 and len(r.stdout.splitlines()) == 2 and
      r.stderr == "<stdin>:1: warning: --deg reads 'pi/2' as 1.5708 degrees; for pi/2 rad write 90\n",
      "--deg with pi/2 in a record: one warning a stream", r.stderr)

sys.exit(tap.done())
