"""One allocation for the large arrays of a run.

The simulators write several arrays of grid length per run (states, outputs,
per-tick signals). Allocated one by one inside the compiled code (numba's
allocator), each was fresh memory that Linux maps on first write, one 4 KiB
page at a time: 2,527 page faults per 200 s quarter-car run and 4,590 per 60 s
full-car run, every run. As views of one numpy allocation, filled in place by
the kernel, the block is reused by the C allocator from one run to the next
once the previous result is released: 0 faults from the second run on
(``python bench/page_faults.py``, docs/scale.md). A caller that keeps every
result gets fresh memory each run and pays the faults (measured by the same
script, "keep" rows); fresh numpy blocks of 4 MiB or more are advised for
transparent huge pages, which makes those faults fewer.

The arrays are views of the block: the block lives as long as any of them.
"""
from __future__ import annotations

import numpy as np

__all__ = ["float_block"]

_ALIGN = 8  # float64 elements: every view starts on a 64-byte boundary of the block


def float_block(*shapes) -> list[np.ndarray]:
    """Uninitialised C-contiguous float64 arrays of the given shapes, views of one allocation."""
    sizes = [int(np.prod(s, dtype=np.int64)) for s in shapes]
    padded = [-(-n // _ALIGN) * _ALIGN for n in sizes]
    raw = np.empty(sum(padded) + _ALIGN)
    skip = (-(raw.ctypes.data // 8)) % _ALIGN  # raw itself to 64 bytes
    out, start = [], skip
    for shape, n, pad in zip(shapes, sizes, padded):
        out.append(raw[start:start + n].reshape(shape))
        start += pad
    return out
