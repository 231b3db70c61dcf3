"""Work shared with forked copies (issue 15, export speed): the same results as in one process,
whatever a copy does, and the same keyframe plan however many processes plan it."""

from __future__ import annotations

import os
import sys

import numpy as np
import pytest
from synthetic import talking_animation

from toonvec.forked import cores, forked_map
from toonvec.formats.lottie import lottie_bytes
from toonvec.formats.plan import plan_keyframes
from toonvec.formats.tracks import read_tracks

linux = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="copies are forked on Linux only")


@linux
def test_every_item_is_done_once_and_in_order_by_both_processes():
    import time

    def work(n: int) -> tuple[int, int]:
        time.sleep(0.01)  # long enough that the copy, started in a few ms, takes its share
        return n * n, os.getpid()

    done = forked_map(work, list(range(40)), 2)
    assert [square for square, _ in done] == [n * n for n in range(40)]
    assert len({pid for _, pid in done}) == 2


@linux
def test_a_copy_that_dies_leaves_its_items_to_this_process():
    import time

    parent = os.getpid()
    died = []

    def work(n: int) -> int:
        if os.getpid() != parent:
            os._exit(3)  # the copy dies outright, mid-item
        time.sleep(0.02)  # the copy starts meanwhile and takes an item
        died.append(n)
        return n + 1

    assert forked_map(work, list(range(40)), 2) == list(range(1, 41))
    # Every item was done here once; the one the copy took when it died was done last, out of turn.
    assert sorted(died) == list(range(40)) and died != sorted(died)


@linux
def test_an_error_surfaces_here_as_it_would_in_one_process():
    def work(n: int) -> int:
        if n == 7:
            raise ValueError("seven")
        return n

    with pytest.raises(ValueError, match="seven"):
        forked_map(work, list(range(10)), 2)


def test_no_copies_for_one_item_or_one_process():
    parent = os.getpid()
    assert forked_map(lambda n: os.getpid(), [1], 4) == [parent]
    assert forked_map(lambda n: os.getpid(), [1, 2, 3], 1) == [parent] * 3


def test_a_process_that_runs_threads_does_not_fork():
    import threading

    stop = threading.Event()
    thread = threading.Thread(target=stop.wait)
    thread.start()
    try:
        assert cores() == 1
    finally:
        stop.set()
        thread.join()


@linux
def test_the_plan_is_the_same_in_one_process_and_in_two():
    tracks = read_tracks(talking_animation(48))
    alone = plan_keyframes(tracks, 0.3, motion=True, easing=True, processes=1)
    shared = plan_keyframes(tracks, 0.3, motion=True, easing=True, processes=2)
    assert lottie_bytes(alone) == lottie_bytes(shared)
    assert alone.max_error == shared.max_error and alone.kept == shared.kept
    for a, b in zip(alone.shapes, shared.shapes):
        assert a.track is b.track  # the tracks stay this process's own
        assert a.frames == b.frames and np.array_equal(a.values, b.values)


@linux
def test_a_copy_is_not_held_up_by_results_bigger_than_the_pipe():
    import time

    parent = os.getpid()

    def work(n: int) -> tuple[int, bytes]:
        time.sleep(0.02)
        return os.getpid(), bytes(300_000)  # several times a pipe's buffer

    done = forked_map(work, list(range(30)), 2)
    by_copy = sum(1 for pid, _ in done if pid != parent)
    assert by_copy >= 5  # about half; a copy stuck on its first send would do one
