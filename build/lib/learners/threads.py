"""One BLAS thread while fitting.

The learners' linear algebra is small (tens of features, a few hundred aggregated rows),
and on a busy machine a multi-threaded BLAS spends more time waking threads than
computing: an L-BFGS solve measured 0.6 ms single-threaded and 7 ms with OpenBLAS's
default thread pool on a loaded two-core machine.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any


@lru_cache(maxsize=1)
def _controller() -> Any:
    from threadpoolctl import ThreadpoolController  # scanning the loaded libraries once costs ~ms

    return ThreadpoolController()


def single_blas_thread() -> Any:
    """A context manager that limits the BLAS thread pools to one thread inside it."""
    return _controller().limit(limits=1)
