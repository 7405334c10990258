"""Every example in the man pages runs as a test.

dhsolve.1: each .EX/.EE block whose first line starts with "$ " is a shell session:
"$ command" lines run (with dhsolve on PATH), the lines after them are the expected
standard output and standard error, merged.  dhsolve.5: each block starting with
"format 1" is a robot file that must load.
"""
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.abspath(os.environ.get("DHSOLVE", os.path.join(ROOT, "dhsolve")))


def unroff(line):
    line = line.replace("\\-", "-").replace("\\e", "\\").replace("\\(aq", "'")
    line = line.replace("\\(dq", '"').replace("\\&", "").replace("\\ ", " ")
    return line


def blocks(path):
    out, cur = [], None
    with open(path, encoding="utf-8") as f:
        for line in f:
            line = line.rstrip("\n")
            if line.startswith(".EX"):
                cur = []
            elif line.startswith(".EE"):
                if cur is not None:
                    out.append(cur)
                cur = None
            elif cur is not None:
                cur.append(unroff(line))
    return out


def main():
    n = 0
    bindir = tempfile.mkdtemp()
    os.symlink(BIN, os.path.join(bindir, "dhsolve"))
    env = dict(os.environ, PATH=bindir + os.pathsep + os.environ["PATH"], LC_ALL="C")
    for page in sorted(os.listdir(os.path.join(ROOT, "man"))):
        if not re.match(r"dhsolve\.[0-9]$", page):
            continue
        for b in blocks(os.path.join(ROOT, "man", page)):
            if b and b[0].startswith("$ "):
                # a session: split into (command, expected) pairs
                i = 0
                while i < len(b):
                    cmd = b[i][2:]
                    j = i + 1
                    while j < len(b) and not b[j].startswith("$ "):
                        j += 1
                    want = "\n".join(b[i + 1:j])
                    r = subprocess.run(["bash", "-c", cmd], cwd=ROOT, env=env,
                                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
                    got = r.stdout.rstrip("\n")
                    n += 1
                    if got == want:
                        print(f"ok {n} - {page}: {cmd}")
                    else:
                        print(f"not ok {n} - {page}: {cmd}")
                        print("# expected:\n# " + want.replace("\n", "\n# "))
                        print("# got:\n# " + got.replace("\n", "\n# "))
                    i = j
            elif b and b[0].strip() == "format 1":
                with tempfile.NamedTemporaryFile("w", suffix=".dh", delete=False) as f:
                    f.write("\n".join(b) + "\n")
                r = subprocess.run([BIN, "info", f.name], stdout=subprocess.DEVNULL,
                                   stderr=subprocess.PIPE, text=True)
                os.unlink(f.name)
                n += 1
                name = next((l.split()[1] for l in b if l.startswith("robot")), "?")
                if r.returncode == 0:
                    print(f"ok {n} - {page}: example robot file '{name}' loads")
                else:
                    print(f"not ok {n} - {page}: example robot file '{name}': {r.stderr.strip()}")
    print(f"1..{n}")


main()
