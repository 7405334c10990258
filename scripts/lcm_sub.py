#!/usr/bin/env python3
"""lcm_sub.py - print or plot dhsolve's LCM messages as they arrive.

    dhsolve fk robots/ur5.dh --lcm --rate 100 < q.txt &
    scripts/lcm_sub.py --channel DHSOLVE_FK            # the same lines as dhsolve's stdout
    scripts/lcm_sub.py --channel 'DHSOLVE_.*' --format json
    scripts/lcm_sub.py --channel DHSOLVE_FK --plot     # the tool position, live (matplotlib)

options:
  --url URL        LCM URL (default: $LCM_DEFAULT_URL, else LCM's udpm default)
  --channel RE     channel regex (default DHSOLVE_.*; LCM anchors it)
  --format F       plain (dhsolve's plain output: the same numbers, the same text) or json
  --seq            plain: start each line with the channel and the sequence number
  --count N        stop after N messages
  --idle S         stop S seconds after the last message (default: never)
  --timeout S      stop after S seconds in all (default: never)
  --plot [WHAT]    plot instead of print: 'xyz' (the tool position, default for poses) or
                   an index list like 0,1,2 into the plain numbers
  --expect N       check: messages seq 0..N-1 arrive, each once (exit status 1 otherwise)
  --compare FILE   check: message seq k holds the numbers of line k+1 of FILE (dhsolve's plain
                   output), exactly
  --ready FILE     create FILE once subscribed (for scripts that start a publisher next)
  --quiet          print nothing per message, only the closing summary (on stderr)

The message types come from lcm-gen (make builds them into build/gen/py); this script finds
them there, or on PYTHONPATH. Needs the `lcm` package from PyPI (make pydeps).
"""
import argparse
import decimal
import json
import math
import os
import struct
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
for d in (os.environ.get("DHSOLVE_LCM_TYPES"), os.path.join(HERE, "..", "build", "gen", "py")):
    if d and os.path.isdir(os.path.join(d, "dhsolve")) and d not in sys.path:
        sys.path.insert(0, d)

try:
    import lcm
except ImportError as e:
    print(f"lcm_sub.py: cannot import lcm ({e}); run 'make pydeps' and use .venv/bin/python",
          file=sys.stderr)
    sys.exit(2)
try:
    from dhsolve import dynamics_t, item_t, jacobian_t, joint_state_t, pose_t, record_t  # noqa: F401
except ImportError as e:
    print(f"lcm_sub.py: cannot import the dhsolve message types ({e}); run make, or set "
          "DHSOLVE_LCM_TYPES to build/gen/py", file=sys.stderr)
    sys.exit(2)

TYPES = {cls._get_packed_fingerprint(): cls
         for cls in (pose_t, jacobian_t, dynamics_t, joint_state_t, record_t)}
LIST, STRING = 2, 8     # item kinds that plain output leaves out (src/out.h)


def fmt(x):
    """the shortest text that reads back to x, as dhsolve prints it (C++ to_chars): the
    shorter of fixed and scientific notation, fixed on a tie"""
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if x == 0:
        return "-0" if math.copysign(1, x) < 0 else "0"
    sign, digits, exp = decimal.Decimal(repr(x)).as_tuple()
    ds = "".join(map(str, digits)).rstrip("0") or "0"
    exp += len("".join(map(str, digits))) - len(ds)     # value = ds * 10^exp
    s = "-" if sign else ""
    point = len(ds) + exp       # digits before the decimal point
    if exp >= 0:
        fixed = ds + "0" * exp
    elif point > 0:
        fixed = ds[:point] + "." + ds[point:]
    else:
        fixed = "0." + "0" * -point + ds
    e = point - 1
    sci = ds[0] + ("." + ds[1:] if len(ds) > 1 else "") + "e" + ("-" if e < 0 else "+") + f"{abs(e):02d}"
    return s + (fixed if len(fixed) <= len(sci) else sci)


def flat(m):
    """the numbers of a message in dhsolve's plain order"""
    out = []
    if isinstance(m, pose_t):
        for f in m.frames:
            out += f
        for r in m.T:
            out += r
    elif isinstance(m, jacobian_t):
        for r in m.J:
            out += r
        if m.rank >= 0:
            out += [m.rank, m.full, int(m.singular), m.manipulability, m.condition] + list(m.sigma)
    elif isinstance(m, dynamics_t):
        for r in m.D:
            out += r
        for r in m.C:
            out += r
        out += m.g
        for mat in m.christoffel:
            for r in mat:
                out += r
        out += m.tau
        out += m.qdd
    elif isinstance(m, joint_state_t):
        out = list(m.q) + list(m.qd) + list(m.qdd) + list(m.tau)
    elif isinstance(m, record_t):
        for it in m.items:
            if it.kind not in (LIST, STRING):
                out += it.v
    return out


def printable(s):
    """a channel name from the network as printable ASCII: other bytes, backslash and quote
    as \\xHH (as dhsolve prints packet names), so it cannot forge a line or drive a terminal"""
    b = s.encode("utf-8", "surrogateescape") if isinstance(s, str) else bytes(s)
    return "".join(chr(c) if 32 <= c <= 126 and c not in (92, 39) else f"\\x{c:02x}" for c in b)


def plain_line(m):
    return " ".join(fmt(float(x)) if isinstance(x, float) else str(x) for x in flat(m))


def jsonable(v):
    if isinstance(v, float):
        return None if not math.isfinite(v) else v
    if isinstance(v, (list, tuple)):
        return [jsonable(x) for x in v]
    if isinstance(v, item_t):
        return {k: jsonable(getattr(v, k)) for k in v.__slots__}
    if isinstance(v, bytes):
        return v.decode("utf-8", "replace")
    return v


def json_line(channel, m):
    d = {"channel": channel, "type": type(m).__name__}
    for k in m.__slots__:
        d[k] = jsonable(getattr(m, k))
    return json.dumps(d, separators=(",", ":"), allow_nan=False)


def load_ref(path):
    with open(path) as f:
        return [[float(t) for t in line.split()] for line in f]


def same(a, b):
    a, b = float(a), float(b)
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return a == b and math.copysign(1, a) == math.copysign(1, b)


class Plot:
    def __init__(self, what):
        import matplotlib.pyplot as plt     # optional: pip install matplotlib
        self.plt = plt
        self.what = what
        self.x, self.ys = [], None
        self.fig, self.ax = plt.subplots()
        self.ax.set_xlabel("seq")
        self.lines = None
        self.last = 0

    def add(self, m):
        if self.what == "xyz" and isinstance(m, pose_t):
            ys, labels = [m.T[0][3], m.T[1][3], m.T[2][3]], ["x", "y", "z"]
        else:
            v = flat(m)
            idx = [0, 1, 2] if self.what == "xyz" else [int(i) for i in self.what.split(",")]
            ys, labels = [float(v[i]) for i in idx if i < len(v)], [f"[{i}]" for i in idx]
        if self.ys is None:
            self.ys = [[] for _ in ys]
            self.lines = [self.ax.plot([], [], label=lab)[0] for lab in labels[:len(ys)]]
            self.ax.legend()
        self.x.append(m.seq)
        for k, y in enumerate(ys[:len(self.ys)]):
            self.ys[k].append(y)
        now = time.monotonic()
        if now - self.last > 0.1:
            self.draw()
            self.last = now

    def draw(self):
        for line, y in zip(self.lines or [], self.ys or []):
            line.set_data(self.x, y)
        self.ax.relim()
        self.ax.autoscale_view()
        self.plt.pause(0.001)


def main():
    ap = argparse.ArgumentParser(description="print or plot dhsolve's LCM messages")
    ap.add_argument("--url")
    ap.add_argument("--channel", default="DHSOLVE_.*")
    ap.add_argument("--format", choices=("plain", "json"), default="plain")
    ap.add_argument("--seq", action="store_true")
    ap.add_argument("--count", type=int, default=0)
    ap.add_argument("--idle", type=float, default=0)
    ap.add_argument("--timeout", type=float, default=0)
    ap.add_argument("--plot", nargs="?", const="xyz")
    ap.add_argument("--expect", type=int, default=0)
    ap.add_argument("--compare")
    ap.add_argument("--ready")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args()

    ref = load_ref(a.compare) if a.compare else None
    checking = a.expect > 0
    st = {"received": 0, "unknown": 0, "first": None, "last": None}
    kept = {}                   # checking: seq -> first packet, decoded after the run
    dup = [0]
    plot = Plot(a.plot) if a.plot else None
    out = sys.stdout

    def handler(channel, data):
        now = time.monotonic()
        if st["first"] is None:
            st["first"] = now
        st["last"] = now
        st["received"] += 1
        cls = TYPES.get(bytes(data[:8]))
        if cls is None:
            st["unknown"] += 1
            return
        if checking:
            # every type starts hash, utime, seq: keep the packet, decode at the end (fast)
            seq = struct.unpack_from(">q", data, 16)[0] if len(data) >= 24 else -1
            if seq in kept:
                dup[0] += 1
            else:
                kept[seq] = (cls, bytes(data))
            if a.quiet:
                return
        try:
            m = cls.decode(data)
        except Exception:
            st["unknown"] += 1
            return
        if plot:
            plot.add(m)
        elif not a.quiet:
            if a.format == "json":
                out.write(json_line(channel, m) + "\n")
            else:
                out.write((f"{printable(channel)} {m.seq} " if a.seq else "") + plain_line(m) + "\n")

    try:
        lc = lcm.LCM(a.url) if a.url else lcm.LCM()
    except Exception as e:
        print(f"lcm_sub.py: cannot start LCM at {a.url or '$LCM_DEFAULT_URL'}: {e}", file=sys.stderr)
        return 2
    sub = lc.subscribe(a.channel, handler)
    if sub is None:     # the udpm self-test failed; lcm returns None here, it does not raise
        print("lcm_sub.py: cannot subscribe (LCM self test failed: check the multicast route)",
              file=sys.stderr)
        return 2
    sub.set_queue_capacity(0)   # unlimited: LCM's default 30 drops silently
    lc.fileno()                 # udpm: receive setup and self-test happen here
    if a.ready:
        open(a.ready, "w").close()

    start = time.monotonic()
    try:
        while True:
            now = time.monotonic()
            if a.count and st["received"] >= a.count:
                break
            if checking and len(kept) >= a.expect and all(s in kept for s in range(a.expect)):
                break
            if a.timeout and now - start > a.timeout:
                break
            if a.idle and now - (st["last"] or start) > a.idle:
                break
            try:
                if lc.handle_timeout(100) < 0:
                    break
            except OSError:     # the end of a file:// log
                break
            if not a.quiet and not plot:
                out.flush()
    except KeyboardInterrupt:
        pass
    except BrokenPipeError:
        return 0
    lc.unsubscribe(sub)
    if plot:
        plot.draw()
        plot.plt.show()

    bad = 0
    if checking:
        for seq, (cls, data) in kept.items():
            if not 0 <= seq < a.expect:
                bad += 1
                continue
            if ref is not None:
                v = flat(cls.decode(data))
                r = ref[seq] if seq < len(ref) else []
                if len(v) != len(r) or not all(same(x, y) for x, y in zip(v, r)):
                    bad += 1
    unique = sum(1 for s in kept if 0 <= s < a.expect)
    span = (st["last"] - st["first"]) if st["received"] > 1 else 0
    rate = (st["received"] - 1) / span if span > 0 else 0
    if checking or a.quiet:
        lost = a.expect - unique
        print(f"lcm_sub.py: expect={a.expect} received={st['received']} unique={unique} lost={lost} "
              f"loss_pct={100.0 * lost / a.expect if a.expect else 0:.3f} dup={dup[0]} bad={bad} "
              f"unknown={st['unknown']} rx_rate_msgs_per_s={rate:.0f}", file=sys.stderr)
    if checking:
        return 0 if unique == a.expect and not dup[0] and not bad and not st["unknown"] else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
