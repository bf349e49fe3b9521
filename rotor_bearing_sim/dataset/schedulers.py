"""Where the cases run: a local process pool (the default) or a Dask distributed cluster.
Both yield each case's record as it finishes and, when left early (an interrupt), stop what
is still running: the finished cases stay written, a case cut short leaves only a temporary
file that the next run removes."""
from __future__ import annotations

import itertools
import os
import signal
import threading
import time
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from multiprocessing import get_context
from typing import Any, Generator, Sequence

from ..errors import SchedulerError
from ..nodes.stop_request import SIGNALS as STOP_SIGNALS
from .cases import labels
from .runner import Task, compute, warm

#: how often a pool worker checks that the study's process is still there, s
PARENT_CHECK_S = 1.0


def _case_error(task: Task, e: Exception) -> SchedulerError:
    return SchedulerError(f"{task.case.id}: {type(e).__name__}: {e}; the finished cases are "
                          "kept: run again with --resume")


def _watch_parent(parent: int) -> None:
    while True:
        time.sleep(PARENT_CHECK_S)
        if os.getppid() != parent:  # the study's process died (e.g. SIGKILL): stop too
            os._exit(1)


def _start_worker(parent: int, kernels: Sequence[Task]) -> None:
    """A pool worker ignores Ctrl-C (the study's process stops it; the worker was started with
    SIGINT and SIGTERM blocked, so that one sent to the process group while it started up
    cannot kill it), ends when the study's process is gone, and loads the stepping loops of
    ``kernels`` before its first case."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()
    for task in kernels:
        warm(task)


def _kernel_choices(tasks: Sequence[Task]) -> list[Task]:
    """One task per stepping loop the ``tasks`` take (by contact model, fault kind and
    matrices): what a worker loads before its first case."""
    chosen: dict[tuple, Task] = {}
    for task in tasks:
        cfg = task.case.config
        key = (cfg.model.contact_model, labels(cfg)["fault"], "stiffness" in task.signals)
        chosen.setdefault(key, task)
    return list(chosen.values())


def local_pool(tasks: Sequence[Task], workers: int) -> Generator[dict[str, Any], None, None]:
    """Run ``tasks`` on ``workers`` local processes (started afresh: spawn, all at once, each
    loading the compiled stepping loops before its first case), with at most two cases per
    worker queued (the next one is there when a worker finishes)."""
    pool = ProcessPoolExecutor(workers, mp_context=get_context("spawn"),
                               initializer=_start_worker,
                               initargs=(os.getpid(), _kernel_choices(tasks)))
    pending = iter(tasks)
    running: dict[Future[dict[str, Any]], Task] = {}
    try:
        # the workers start on the first submissions, with the stop signals blocked: one
        # arriving meanwhile waits (and is delivered here when unblocked), not lost
        signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS)
        try:
            for first in itertools.islice(pending, 2 * workers):
                running[pool.submit(compute, first)] = first
        finally:
            signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)
        while True:
            while len(running) < 2 * workers:
                task = next(pending, None)
                if task is None:
                    break
                running[pool.submit(compute, task)] = task
            if not running:
                pool.shutdown()
                return
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for future in done:
                task = running.pop(future)
                try:
                    result = future.result()
                except BrokenProcessPool:
                    raise SchedulerError("a worker process died (killed?); the finished cases "
                                         "are kept: run again with --resume") from None
                except Exception as e:  # noqa: BLE001 - reported as one line, the study stops
                    raise _case_error(task, e) from None
                yield result
    finally:  # left early (an interrupt, an error): the cases still running are abandoned
        processes = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for p in processes:
            p.terminate()
        for p in processes:
            p.join()


def dask_cluster(tasks: Sequence[Task], address: str) -> Generator[dict[str, Any], None, None]:
    """Run ``tasks`` on the Dask distributed cluster at ``address`` (``tcp://host:port``) whose
    workers can import this package and write to the output directory."""
    from distributed import Client, KilledWorker, as_completed

    try:
        client = Client(address, timeout=10, set_as_default=False)
    except OSError as e:
        raise SchedulerError(f"--scheduler {address}: cannot connect ({e})") from None
    futures = []
    try:
        futures = client.map(compute, list(tasks), pure=False)
        task_of = dict(zip(futures, tasks))
        for future in as_completed(futures, loop=client.loop):
            try:
                result = future.result()
            except KilledWorker as e:
                raise SchedulerError(f"the cluster's workers died running a case ({e}); the "
                                     "finished cases are kept: run again with --resume") \
                    from None
            except Exception as e:  # noqa: BLE001 - reported as one line, the study stops
                raise _case_error(task_of[future], e) from None
            yield result
    finally:
        client.cancel(futures)
        client.close()
