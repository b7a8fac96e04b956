"""Back-off / blend screens, probes and certificates of a fast80 controller with examples/sound/backoff_direct.py's
functions (its K200 replaced by BASE).

    OMP_NUM_THREADS=1 .venv/bin/python examples/sound/fast80/backoff.py BASE.json screen ALPHA [ALPHA ...]
    OMP_NUM_THREADS=1 .venv/bin/python examples/sound/fast80/backoff.py BASE.json blend A B      # u = A K y + B K_sound y
    OMP_NUM_THREADS=1 .venv/bin/python examples/sound/fast80/backoff.py BASE.json probe ALPHA     # one margin solve at gamma 2105
    OMP_NUM_THREADS=1 .venv/bin/python examples/sound/fast80/backoff.py BASE.json probe-blend A B
    OMP_NUM_THREADS=1 .venv/bin/python examples/sound/fast80/backoff.py BASE.json certify ALPHA OUT.json|- [RTOL]
    OMP_NUM_THREADS=1 .venv/bin/python examples/sound/fast80/backoff.py BASE.json certify-blend A B OUT.json|- [RTOL]
(certificates: certify_switched(max_missed=0, bisect_rtol=RTOL (default 3.0), try_direct=False); the file written
records "base": K200 in info because backoff_direct.certify does; the real base is BASE, also stored as "base_fast80")
"""
import sys

sys.path.insert(0, "examples/sound")
import backoff_direct as bd  # noqa: E402

from netsus.control import DOFController  # noqa: E402

BASE = sys.argv[1]
bd.base = lambda: DOFController.load(BASE).at(1.0)
bd.K200 = BASE          # so that the written file's info["base"] names the real base

if __name__ == "__main__":
    cmd, a = sys.argv[2], sys.argv[3:]
    if cmd == "screen":
        for x in a:
            bd.screen(float(x))
    elif cmd == "blend":
        bd.screen(float(a[0]), b=float(a[1]))
    elif cmd == "probe":
        bd.probe(float(a[0]))
    elif cmd == "probe-blend":      # probe-blend A B: the probe of u = A K y + B K_sound y
        b = float(a[1])
        bd.scaled = lambda m, x: bd.blend(x, b)
        bd.probe(float(a[0]))
    elif cmd == "certify":
        bd.certify(float(a[0]), None if a[1] == "-" else a[1], float(a[2]) if len(a) > 2 else 3.0, try_direct=False)
    elif cmd == "certify-blend":
        bd.certify(float(a[0]), None if a[2] == "-" else a[2], float(a[3]) if len(a) > 3 else 3.0, b=float(a[1]),
                   try_direct=False)
