"""Every example in the man pages and the README runs as a test.

dhsolve.1: each .EX/.EE block whose first line starts with "$ " is a shell session:
"$ command" lines run (with dhsolve on PATH), the lines after them are the expected
standard output and standard error, merged.  dhsolve.5: each block starting with
"format 1" is a robot file that must load.  README.md: each ```sh block with "$ " lines is
a session the same way; a command line ending in "|" or "\\" goes on on the next line, and
"# " lines and blank lines between commands are comments.  README sessions run in a
scratch directory with robots/ linked, so the files they write land there."""
import os
import re
import shutil
import subprocess
import sys
import tempfile

import tap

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


def md_blocks(path):
    out, cur = [], None
    with open(path, encoding="utf-8") as f:
        for line in f:
            line = line.rstrip("\n")
            if cur is None and line.startswith("```sh"):
                cur = []
            elif cur is not None and line.startswith("```"):
                out.append(cur)
                cur = None
            elif cur is not None:
                cur.append(line)
    return out


def sessions(b, comments):
    """(command, expected output) pairs of a block of "$ " lines"""
    i = 0
    while i < len(b):
        if not b[i].startswith("$ "):
            i += 1
            continue
        cmd = [b[i][2:]]
        i += 1
        while comments and cmd[-1].rstrip().endswith(("|", "\\")) and i < len(b):
            cmd.append(b[i])
            i += 1
        j = i
        while j < len(b) and not b[j].startswith("$ ") and not (comments and b[j] == ""):
            j += 1
        yield "\n".join(cmd), "\n".join(b[i:j])
        i = j


def run_session(where, b, cwd, env, comments=False):
    for cmd, want in sessions(b, comments):
        r = subprocess.run(["bash", "-c", cmd], cwd=cwd, env=env,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        got = r.stdout.rstrip("\n")
        tap.check(got == want, f"{where}: {cmd.splitlines()[0]}",
                  "expected:\n" + want + "\ngot:\n" + got)


def main():
    bindir = tempfile.mkdtemp()
    os.symlink(BIN, os.path.join(bindir, "dhsolve"))
    env = dict(os.environ, PATH=bindir + os.pathsep + os.environ["PATH"], LC_ALL="C")
    for page in sorted(os.listdir(os.path.join(ROOT, "man"))):
        if not re.match(r"dhsolve\.[0-9]$", page):
            continue
        for b in blocks(os.path.join(ROOT, "man", page)):
            if b and b[0].startswith("$ "):
                run_session(page, b, ROOT, env)
            elif b and b[0].strip() == "format 1":
                with tempfile.NamedTemporaryFile("w", suffix=".dh", delete=False) as f:
                    f.write("\n".join(b) + "\n")
                r = subprocess.run([BIN, "info", f.name], stdout=subprocess.DEVNULL,
                                   stderr=subprocess.PIPE, text=True)
                os.unlink(f.name)
                name = next((l.split()[1] for l in b if l.startswith("robot")), "?")
                tap.check(r.returncode == 0, f"{page}: example robot file '{name}' loads", r.stderr.strip())
    scratch = tempfile.mkdtemp()
    os.symlink(os.path.join(ROOT, "robots"), os.path.join(scratch, "robots"))
    for b in md_blocks(os.path.join(ROOT, "README.md")):
        if any(line.startswith("$ ") for line in b):
            run_session("README.md", b, scratch, env, comments=True)
    shutil.rmtree(scratch)
    shutil.rmtree(bindir)
    return tap.done()


sys.exit(main())
