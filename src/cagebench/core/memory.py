"""Fresh memory without page-fault stalls: no transparent huge pages on numpy's arrays,
freed blocks kept for reuse (glibc malloc).

numpy asks the kernel for transparent huge pages (madvise) on every array of 4 MB or more.
Where the kernel's THP defrag setting is "madvise" (the 2-core CI machine, a Firecracker
VM, has it) a fault in such a region compacts memory synchronously once the process has
used and freed a few GB: filling a new 730 MB array took 3.4 s in the flexible-body build
against 0.24 s without the advice.
Besides, glibc serves every block above its mmap threshold (at most 32 MB) with a fresh
mmap and unmaps it when freed, so each large temporary is faulted in again. ``tune_memory``
turns numpy's advice off (numpy's own switch, as NUMPY_MADVISE_HUGEPAGE=0 does) and raises
glibc's mmap threshold to 1 GB and its trim threshold to 2 GB (mallopt), so freed blocks
stay mapped and are reused. The price: the resident set stays at its peak until the
process ends (the trade Dask documents for MALLOC_TRIM_THRESHOLD_), and arrays use 4 kB
pages (measured: a sparse product 0.46 s -> 0.60 s). Figures: docs/studies.md "Throughput".
"""
from __future__ import annotations

import ctypes
import ctypes.util
import sys

M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3        # malloc.h
_done = False


def tune_memory() -> bool:
    """Apply both settings once per process; True if glibc took its thresholds."""
    global _done
    if _done:
        return True
    try:
        from numpy._core import multiarray
    except ImportError:                            # numpy < 2
        from numpy.core import multiarray
    multiarray._set_madvise_hugepage(False)
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        _done = bool(libc.mallopt(M_MMAP_THRESHOLD, 1 << 30) and
                     libc.mallopt(M_TRIM_THRESHOLD, 2 ** 31 - 1))
    except (OSError, AttributeError):              # not glibc (musl has no mallopt)
        _done = False
    return _done
