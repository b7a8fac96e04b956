"""One fresh allocation for the large arrays of a run.

The simulators write several arrays of grid length per run (states, outputs,
per-tick signals). Allocated one by one, each is fresh memory that the OS
maps on first write, one 4 KiB page at a time (one page fault each: 2,527
faults per 200 s quarter-car run and 4,590 per 60 s full-car run before, 0
after; ``python bench/page_faults.py``, docs/scale.md). numpy asks Linux for transparent huge
pages (``madvise(MADV_HUGEPAGE)``) for allocations of 4 MiB or more, so one
block holding all of them is mapped 2 MiB at a time. Where huge pages are off
(``/sys/kernel/mm/transparent_hugepage/enabled`` = never) nothing changes but
the number of allocations.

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
