"""Every netsus module can be the first one a user imports (no circular-import failure).

Each module is imported into an interpreter that has no netsus module loaded: a subprocess, with
``sys.modules`` cleared of netsus between modules (numpy, scipy and numba stay loaded, so the whole
scan takes a few seconds).
"""
import subprocess
import sys

SCAN = r"""
import importlib, pkgutil, sys, traceback
import netsus
names = sorted(m.name for m in pkgutil.walk_packages(netsus.__path__, "netsus.") if not m.name.endswith("__main__"))
failed = []
for name in names:
    for key in [k for k in sys.modules if k == "netsus" or k.startswith("netsus.")]:
        del sys.modules[key]
    try:
        importlib.import_module(name)
    except Exception:
        failed.append(name + ": " + traceback.format_exc().strip().splitlines()[-1])
print(len(names))
print("\n".join(failed))
"""


def test_every_module_imports_first():
    out = subprocess.run([sys.executable, "-c", SCAN], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.strip().splitlines()
    assert int(lines[0]) > 50                      # the scan found the package's modules
    assert lines[1:] == [], "modules that fail as the first import:\n" + "\n".join(lines[1:])
