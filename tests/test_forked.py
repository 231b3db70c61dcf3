"""Work shared with forked copies (issue 15, export speed): the same results as in one process,
whatever a copy does, and the same keyframe plan however many processes plan it."""

from __future__ import annotations

import itertools
import os
import sys

import numpy as np
import pytest
from synthetic import talking_animation

from toonvec.forked import cores, forked_each, forked_map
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


@linux
def test_the_earliest_error_surfaces_whichever_process_met_it():
    import time

    def work(n: int) -> int:
        time.sleep(0.01)
        if n in (3, 30):
            raise ValueError(f"item {n}")
        return n

    for _ in range(3):  # the copy may take item 3, or this process may: the same error either way
        with pytest.raises(ValueError, match="item 3$"):
            forked_map(work, list(range(40)), 2)


@linux
def test_results_are_handed_over_here_as_they_come():
    import time
    import threading

    seen = []

    def work(n: int) -> int:
        time.sleep(0.01)
        return n

    forked_each(work, list(range(20)), 2, lambda index, result: seen.append((index, result, threading.get_ident())))
    assert sorted(seen)[0][:2] == (0, 0) and sorted(i for i, _, _ in seen) == list(range(20))
    assert {ident for _, _, ident in seen} == {threading.get_ident()}


def _ranged(animation, bad: tuple[int, ...] = ()):
    """``animation`` with a ``frame_range`` (as the pipeline's), frames in ``bad`` drawn without
    their last shape (a topology error, as a broken drawer would make)."""
    from dataclasses import replace

    def frame_range(start: int, stop: int):
        for k, drawing in enumerate(itertools.islice(animation.frames(), start, stop), start=start):
            yield replace(drawing, shapes=drawing.shapes[:-1]) if k in bad else drawing

    return replace(animation, frames=lambda: frame_range(0, animation.frame_count), frame_range=frame_range)


@linux
def test_drawing_shared_between_the_cores_reads_the_same_tracks():
    animation = talking_animation(96)
    counted = []
    shared = read_tracks(_ranged(animation), counted.append)
    alone = read_tracks(animation)
    assert sum(counted) == 96
    assert np.array_equal(shared.rotation, alone.rotation)
    for a, b in zip(shared.shapes, alone.shapes, strict=True):
        assert np.array_equal(a.points, b.points)
        assert (a.opacity is None) == (b.opacity is None)


@linux
def test_a_bad_frame_drawn_by_either_process_is_the_first_reported():
    from toonvec.errors import TopologyError

    for bad in ((20,), (70,), (70, 20), (90,)):
        with pytest.raises(TopologyError) as caught:
            read_tracks(_ranged(talking_animation(96), bad))
        assert caught.value.frame == min(bad), bad


@linux
def test_a_copy_ended_early_says_nothing_even_under_the_commands_signal_handlers():
    """toonvec's command turns SIGTERM into an exception; a copy it ends must not inherit that and
    print a traceback on its way out (a full-disk export printed 15 lines instead of its one)."""
    import subprocess
    import textwrap
    from pathlib import Path

    script = textwrap.dedent("""
        import signal, sys, time
        from toonvec.forked import forked_map

        def handler(number, frame):
            raise KeyboardInterrupt
        for number in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
            signal.signal(number, handler)

        def work(n):
            if n == 0:
                time.sleep(0.3)  # the copy is busy with item 1 by now
                raise ValueError("stop")
            time.sleep(5)
            return n

        try:
            forked_map(work, [0, 1, 2], 2)
        except ValueError:
            print("error seen", file=sys.stderr)
        for _ in range(8):  # and copies that are just exiting when the work is done (a race: 1 in 3 before)
            forked_map(lambda n: n, list(range(50)), 2)
    """)
    root = Path(__file__).resolve().parent.parent
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120,
                          env={**os.environ, "PYTHONPATH": str(root)}, check=False)
    assert done.returncode == 0 and done.stderr.strip() == "error seen", done.stderr
