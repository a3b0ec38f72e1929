"""Running a sweep's independent cells: in this process, in a local process pool, or as Ray tasks.

A study is a list of :class:`Cell` s (one study × learner, one robot episode, ...), each a
key (JSON scalars that name it) and the picklable arguments of a module-level function
that computes its result (plain JSON: rows of ``results.csv``). The cells are independent,
so any engine may run them in any order; :func:`run_cells` returns the results in the
cells' own order, each passed once through JSON (what the journal stores), so the files a
sweep writes are the same bytes whatever the engine, the number of workers, or how often
the sweep was interrupted and resumed.

Engines (:class:`Engine`):

* ``serial`` — in this process (``--workers 1``);
* ``pool`` — a ``concurrent.futures.ProcessPoolExecutor`` with the ``forkserver`` context
  (``spawn`` where there is none): no fork of a parent that holds MuJoCo or BLAS threads;
  each worker limits every BLAS/OpenMP pool to one thread, since the cells are already
  one per core and oversubscribed BLAS threads only wait on each other;
* ``ray`` — Ray tasks of one CPU each (``ray.init(address=...)``; no address: a local
  instance with ``workers`` CPUs), for clusters. Ray is the optional extra ``.[ray]``.

Finished cells go to an optional :class:`teabot.experiments.journal.Journal` (and the
progress reporter) as they finish, so a killed sweep resumes where it stopped.
"""

from __future__ import annotations

import json
import os
import socket
import sys
import tempfile
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Iterator, Sequence

Key = tuple  # JSON scalars naming a cell
# How long to wait for a Ray head before calling its address unreachable (seconds).
RAY_CONNECT_TIMEOUT = 3.0
_SINGLE_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


class EngineError(ValueError):
    """An engine that cannot run: a worker count below 1, Ray missing, a Ray address that cannot be reached."""


@dataclass(frozen=True)
class Cell:
    """One independent piece of a sweep: ``key`` names it (JSON scalars), ``args`` is what its function gets."""

    key: Key
    args: Any


@dataclass(frozen=True)
class Engine:
    """How cells run: ``kind`` is ``serial``, ``pool`` or ``ray``; ``workers`` processes (or local Ray CPUs)."""

    kind: str = "serial"
    workers: int = 1
    address: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in ("serial", "pool", "ray"):
            raise EngineError(f"unknown engine {self.kind!r}; known: serial, pool, ray")
        if isinstance(self.workers, bool) or not isinstance(self.workers, int) or self.workers < 1:
            raise EngineError(f"--workers must be a whole number >= 1, got {self.workers}")

    @classmethod
    def choose(cls, workers: int | None, ray: str | None | bool = False) -> "Engine":
        """The engine of the CLI options: ``--ray [ADDRESS]`` (``ray`` is ``None`` for no address, a
        string for one, ``False`` when not given), else ``--workers N`` (``None``: every core;
        1: this process)."""
        count = default_workers() if workers is None else workers
        if ray is not False:
            engine = cls("ray", count, ray or None)
            engine.check_ray()
            return engine
        engine = cls("pool" if count > 1 else "serial", count)
        return engine

    def describe(self) -> str:
        if self.kind == "ray":
            return f"Ray at {self.address}" if self.address else f"a local Ray instance ({self.workers} CPUs)"
        return "this process" if self.kind == "serial" else f"{self.workers} local worker processes"

    def check_ray(self) -> None:
        """Before any work: Ray importable, and connected (or a local instance started). A remote address is
        probed first (TCP, :data:`RAY_CONNECT_TIMEOUT`), then ``ray.init`` is given as long to find a Ray
        head there (``RAY_gcs_server_port_wait_time_s``; it would retry for 20 s or more)."""
        try:
            import ray
        except ImportError:
            raise EngineError("--ray needs Ray: pip install -e '.[ray]'") from None
        if ray.is_initialized():
            return
        remote = self.address not in (None, "local")
        if remote and self.address != "auto":
            host, port = _host_port(self.address)
            try:
                socket.create_connection((host, port), timeout=RAY_CONNECT_TIMEOUT).close()
            except OSError as exc:
                raise EngineError(f"--ray {self.address}: cannot reach a Ray head there "
                                  f"({exc.strerror or exc})") from None
        # No runtime_env: its agent starts a dedicated worker per environment, seconds per task on a small
        # machine. Each task limits its BLAS pools itself (_single_threaded); a local instance's workers
        # also inherit these variables from the raylet this process starts.
        options: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False, "logging_level": "ERROR"}
        if not remote:
            options.update(num_cpus=self.workers, object_store_memory=100 * 1024**2)
            for name in _SINGLE_THREAD_VARS:
                os.environ.setdefault(name, "1")
        os.environ.setdefault("RAY_gcs_server_port_wait_time_s", str(int(RAY_CONNECT_TIMEOUT)))
        try:
            with _quiet_stderr():  # Ray's C++ client logs every retry on file descriptor 2
                ray.init(address=self.address or "local", **options)
        except (ConnectionError, RuntimeError, ValueError) as exc:
            raise EngineError(f"--ray {self.address}: {str(exc).splitlines()[0]}") from None

    def map(self, function: Callable[[Any], Any], cells: Sequence[Cell]) -> Iterator[tuple[Key, Any]]:
        """``(key, function(cell.args))`` for every cell, in the order they finish."""
        if not cells:
            return iter(())
        if self.kind == "serial":
            return ((cell.key, _single_threaded(function, cell.args)) for cell in cells)
        if self.kind == "pool":
            return _pool_map(function, cells, min(self.workers, len(cells)))
        return _ray_map(function, cells, self)


@contextmanager
def _quiet_stderr() -> Iterator[None]:
    """File descriptor 2 goes to a scratch file inside (C++ libraries write there, not to ``sys.stderr``)."""
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile() as scratch:
        os.dup2(scratch.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)


def default_workers() -> int:
    """Every core this process may run on (``os.sched_getaffinity`` where it exists, else ``os.cpu_count``)."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # macOS, Windows
        return max(os.cpu_count() or 1, 1)


def _host_port(address: str) -> tuple[str, int]:
    rest = address.split("://", 1)[-1].rstrip("/")
    host, _, port = rest.rpartition(":")
    if not host:
        host, port = rest, "10001" if address.startswith("ray://") else "6379"
    try:
        return host.strip("[]"), int(port)
    except ValueError:
        raise EngineError(f"--ray {address}: not HOST:PORT, ray://HOST:PORT or auto") from None


def _single_threaded(function: Callable[[Any], Any], args: Any) -> Any:
    """``function(args)`` with every BLAS/OpenMP pool of this process limited to one thread,
    its result passed through JSON (what a journal would give back: the same bytes for every engine)."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):
        result = function(args)
    return json.loads(json.dumps(result))


def _worker_init() -> None:
    import signal

    for name in _SINGLE_THREAD_VARS:  # for libraries loaded later in the worker
        os.environ[name] = "1"
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle: it stops the sweep


def _pool_map(function: Callable[[Any], Any], cells: Sequence[Cell], workers: int) -> Iterator[tuple[Key, Any]]:
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    methods = multiprocessing.get_all_start_methods()
    context = multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_worker_init)
    try:
        pending = {pool.submit(_single_threaded, function, cell.args): cell.key for cell in cells}
        while pending:
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in finished:
                key = pending.pop(future)
                yield key, future.result()
    except BaseException:  # interrupted, or a cell failed: nothing more starts; running cells end on their own
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def _ray_map(function: Callable[[Any], Any], cells: Sequence[Cell], engine: Engine) -> Iterator[tuple[Key, Any]]:
    """Ray tasks of one CPU each; Ray stays up for the sweep's next stage (it shuts down with the process)."""
    import ray

    engine.check_ray()
    task = ray.remote(num_cpus=1, max_retries=0)(_single_threaded)
    pending = {task.remote(function, cell.args): cell.key for cell in cells}
    try:
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                yield pending.pop(ref), ray.get(ref)
    finally:
        for ref in pending:
            ray.cancel(ref, force=True)


def run_cells(function: Callable[[Any], Any], cells: Sequence[Cell], engine: Engine, journal: Any = None,
              progress: Any = None, on_result: Callable[[Key, Any], None] | None = None) -> list[Any]:
    """The result of every cell, in the order of ``cells``: those ``journal`` already holds are not
    run again; each one that finishes is handed to ``on_result`` (in this process: a cache a cluster's
    workers need not see), appended to the journal and counted by ``progress`` at once."""
    keys = [cell.key for cell in cells]
    if len(set(keys)) != len(keys):
        raise ValueError("two cells of one sweep share a key")
    done: dict[Key, Any] = dict(journal.finished) if journal is not None else {}
    todo = [cell for cell in cells if cell.key not in done]
    if progress is not None:
        progress.skip(len(cells) - len(todo))
    for key, result in engine.map(function, todo):
        done[key] = result
        if on_result is not None:
            on_result(key, result)
        if journal is not None:
            journal.append(key, result)
        if progress is not None:
            progress.update()
    return [done[key] for key in keys]


def flatten(results: Iterable[list[Any]]) -> list[Any]:
    """The rows of cells that each give a list of rows, in cell order."""
    return [row for rows in results for row in rows]
