"""Per-frame work of a stage on several threads.

The depth and masks stages spend their time in OpenCV and in NumPy on whole images, which
release the GIL: threads over a recording's frames use the cores without a process pool's
copies of the recording (one recording, one process; ``process --workers`` runs recordings in
parallel processes on top). Each frame's work reads its inputs and writes its outputs itself, so
only small results come back, in the frames' order, whatever the number of threads.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from concurrent.futures import ThreadPoolExecutor
from typing import TypeVar

T = TypeVar("T")
R = TypeVar("R")


def map_in_threads(fn: Callable[[T], R], items: Iterable[T], threads: int = 1) -> list[R]:
    """``[fn(x) for x in items]`` on ``threads`` threads (1: in this one). The first exception
    raised by a frame is raised here, after cancelling the frames not yet started."""
    if threads <= 1:
        return [fn(x) for x in items]
    pool = ThreadPoolExecutor(threads, thread_name_prefix="frames")
    try:
        return list(pool.map(fn, items))
    finally:
        pool.shutdown(cancel_futures=True)
