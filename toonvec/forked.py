"""Independent pieces of work shared between this process and forked copies of it, one per core.

Why a fork: the work's inputs (a clip's poses and drawings: hundreds of MB at 36,000 frames) are
in memory already, and a forked copy shares them without pickling a byte; only the results
travel back, through a pipe. Why only sometimes: a fork copies whatever locks other threads
hold at that moment (OpenCV's pool, a decoder's reader), so it is made only by a process that
runs one thread, on Linux, and never by a process that ``multiprocessing`` started (a batch
worker, whose pool fills the cores already).

Every piece is computed by the same code whichever process takes it, so the results are the
same as computing them in a row. A copy that fails or dies simply leaves its pieces undone, and
this process computes them itself: an error then surfaces here, the earliest piece's first, as
it would have without copies.
"""

from __future__ import annotations

import multiprocessing
import os
import queue
import signal
import sys
import threading
from collections.abc import Callable, Sequence
from multiprocessing.connection import Connection
from typing import Any, TypeVar

#: The signals that end a run (see ``toonvec.cli``): a copy takes their default action.
_SIGNALS = {getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name)}
Item = TypeVar("Item")
Result = TypeVar("Result")


def cores() -> int:
    """How many processes are worth sharing work between here (1: work in this process only)."""
    if not sys.platform.startswith("linux") or multiprocessing.parent_process() is not None:
        return 1
    if threading.active_count() > 1:
        return 1
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return 1


def forked_map(work: Callable[[Item], Result], items: Sequence[Item], processes: int) -> list[Result]:
    """``[work(item) for item in items]``, shared by this process and ``processes - 1`` forked copies
    (see :func:`forked_each`)."""
    results: dict[int, Result] = {}
    forked_each(work, items, processes, results.__setitem__)
    return [results[index] for index in range(len(items))]


def forked_each(work: Callable[[Item], Result], items: Sequence[Item], processes: int,
                take: Callable[[int, Result], None]) -> None:
    """``take(index, work(item))`` for every item, once each, in this process's thread, in the order
    the results come; ``work`` runs here and in ``processes - 1`` forked copies.

    Each process takes the next item nobody has taken (so put the longest first), until none is
    left; a copy sends each result as soon as it has it, and ``take`` sees it while this process
    works on, so results need not pile up.
    """
    copies = min(processes, len(items)) - 1
    if copies < 1:
        for index, item in enumerate(items):
            take(index, work(item))
        return
    context = multiprocessing.get_context("fork")
    taken = context.RawValue("l", 0)
    lock = context.Lock()

    def next_item() -> int:
        with lock:
            index = taken.value
            taken.value = index + 1
        return index

    arrived: queue.Queue[tuple[int, Any] | None] = queue.Queue()
    done: set[int] = set()

    def hand_over(block: bool) -> int:
        """Give ``take`` what the copies sent; how many copies said they were finished."""
        finished = 0
        while True:
            try:
                message = arrived.get(block=block)
            except queue.Empty:
                return finished
            if message is None:
                finished += 1
            else:
                done.add(message[0])
                take(*message)
            if block:
                return finished

    children: list[tuple[Any, Connection, threading.Thread]] = []
    try:
        for _ in range(copies):
            receiver, sender = context.Pipe(duplex=False)
            child = context.Process(target=_serve, args=(work, items, next_item, sender), daemon=True)
            # The copy must not run this process's handlers (the command's turn a signal into an
            # exception, which would unwind the copy noisily): signals wait until it has reset them.
            blocked = signal.pthread_sigmask(signal.SIG_BLOCK, _SIGNALS)
            try:
                child.start()
            finally:
                signal.pthread_sigmask(signal.SIG_SETMASK, blocked)
            sender.close()
            children.append((child, receiver, threading.Thread(target=_collect, args=(receiver, arrived), daemon=True)))
        for _, _, reader in children:
            # A result bigger than the pipe's buffer would hold its copy up until this process
            # read it: a thread takes each one as it comes (started after the last fork, so no
            # copy inherits a thread's half-held state).
            reader.start()
        finished = 0
        while (index := next_item()) < len(items):
            try:
                result = work(items[index])
            except Exception:
                _stop(children)
                for earlier in range(index):  # an earlier item's error comes first, as in a row
                    if earlier not in done:
                        work(items[earlier])
                raise  # (a Ctrl-C, not an Exception, ends the work at once)
            done.add(index)
            take(index, result)
            finished += hand_over(block=False)
        while finished < copies:  # the copies are done (or died) ...
            finished += hand_over(block=True)
        for index in range(len(items)):  # ... and what they did not send is done here
            if index not in done:
                take(index, work(items[index]))
    finally:
        _stop(children)


def _stop(children: list[tuple[Any, Connection, threading.Thread]]) -> None:
    """End the copies still running and release their pipes; safe to call twice."""
    for child, receiver, reader in children:
        exiting = reader.ident is not None and not reader.is_alive()  # it closed its end: let it finish
        child.join(timeout=1.0 if exiting else 0.0)
        if child.is_alive():
            child.terminate()
        child.join()
        if reader.ident is not None:
            reader.join()
        receiver.close()


def _collect(receiver: Connection, arrived: queue.Queue[tuple[int, Any] | None]) -> None:
    """Pass a copy's (index, result) pairs on until it closes its end, then None."""
    try:
        while True:
            arrived.put(receiver.recv())
    except (EOFError, OSError):
        pass
    finally:
        arrived.put(None)


def _serve(work: Callable[[Any], Any], items: Sequence[Any], next_item: Callable[[], int], sender: Connection) -> None:
    """A copy's loop: take items, send (index, result) back; on any failure, stop quietly (the
    parent computes what was not sent, and reports its error itself)."""
    for number in _SIGNALS:  # ended by a signal the way any process is: quietly, at once
        signal.signal(number, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, _SIGNALS)
    try:
        while (index := next_item()) < len(items):
            sender.send((index, work(items[index])))
    except BaseException:  # noqa: BLE001 - including a Ctrl-C: the parent handles it
        pass
    finally:
        sender.close()
