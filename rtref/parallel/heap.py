"""Keep freed memory in the process: the page faults a vectorized tracer would otherwise pay.

A wavefront tracer allocates and frees arrays of a chunk's size (hundreds of kilobytes to a
few megabytes) thousands of times a render. GNU libc's ``malloc`` serves blocks above its
*mmap threshold* (128 KiB at start) with fresh pages from the kernel, and gives free memory
at the top of the heap back once it exceeds the *trim threshold*. Every page it gets back
costs a page fault (the kernel zeroes, or for a forked worker copies, 4 KiB) on next use.
Measured on the benchmark scene (1024x768, float32): the first render in a fresh process took
about 95 000 faults and 0.28 s of kernel time, and a freshly forked worker about 30 000 faults
per render, every render; with the thresholds raised, a few thousand and about 0 s.

glibc raises the thresholds by itself once it has freed a block of a given size, which
is why a long-running process is fast from its second render; :func:`keep_freed_memory`
raises them at once. It is called by the processes rtref owns (the command line and the
workers of :mod:`rtref.parallel`), not on ``import rtref``, as it is a setting of the whole
process.
"""

from __future__ import annotations

import ctypes
import platform

__all__ = ["keep_freed_memory", "MMAP_THRESHOLD", "TRIM_THRESHOLD"]

MMAP_THRESHOLD = 32 << 20   # bytes: glibc's largest mmap threshold on 64-bit systems
TRIM_THRESHOLD = 256 << 20  # bytes of free memory kept at the top of the heap
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3  # mallopt's parameter numbers (malloc.h)


def keep_freed_memory() -> bool:
    """Raise glibc's mmap and trim thresholds; True if the allocator took them.

    A no-op (False) where the C library is not glibc (macOS, Windows, musl).
    """
    if platform.system() != "Linux" or platform.libc_ver()[0] != "glibc":
        return False
    mallopt = getattr(ctypes.CDLL(None), "mallopt", None)
    if mallopt is None:
        return False
    return bool(mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD)) and bool(
        mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD))
