"""``--mouth both`` (#27): the voice's closures land where the video's lips come closest, and shut them.

The tracked poses are the male model's mouth opened by the transformer's own ``set_opening``, a
frame at a time; the closures are the real ``voiced_track``. On obama2s, ``both`` is compared with
``video`` against the tracked opening (Spearman), as benchmarks/bench_voice.py --clip prints it.
"""

from __future__ import annotations

import numpy as np
import pytest

from toonvec.contracts import MouthCue, Pose
from toonvec.model import load_model
from toonvec.transform.sequence import TimedPose
from toonvec.transform.transformer import TransformSettings, set_opening
from toonvec.voice.letters import SHUT
from toonvec.voice.poses import voiced_track

FPS = 30.0
JAW = TransformSettings().jaw_share


def _opening(pose: Pose) -> float:
    p = pose.points
    return (p["2.3"][1] - p["2.2"][1]) / (p["8.3"][0] - p["8.4"][0])


def _track(model, openings):
    """Poses opened to each of ``openings`` (share of the mouth's width), one a frame, as a stream."""
    width = model.points["8.3"][0] - model.points["8.4"][0]
    for k, share in enumerate(openings):
        points = dict(model.points)
        set_opening(points, share * width, JAW)
        yield TimedPose(k, k / FPS, Pose(points), True)


def _voiced(openings, cues):
    model = load_model("male")
    out = list(voiced_track(_track(model, openings), model, cues, jaw_share=JAW))
    assert [p.index for p in out] == list(range(len(openings)))
    return [_opening(p.pose) for p in out], [p.pose.viseme for p in out]


def _cue(first: int, last: int) -> tuple[MouthCue, ...]:
    """Rest, a closure over frames ``first``..``last``, rest."""
    a, b = (first - 0.5) / FPS, (last + 0.5) / FPS
    return MouthCue(0.0, a, "X"), MouthCue(a, b, "A"), MouthCue(b, 1.0, "X")


def test_a_late_closure_moves_onto_the_videos_mumbled_m_and_shuts_it():
    openings = [0.2] * 30
    openings[10:12] = [0.07, 0.06]  # the lips nearly meet: a mumbled m
    got, visemes = _voiced(openings, _cue(13, 14))  # the recogniser heard it three frames late
    assert all(g < SHUT for g in got[10:12]) and visemes[10:12] == ["A", "A"]
    assert np.allclose(got[:10] + got[12:], openings[:10] + openings[12:]) and set(visemes[12:]) == {""}


def test_a_closure_with_no_closing_lips_near_stays_and_still_shuts():
    openings = [0.2] * 30
    openings[25] = 0.0  # shut, but further than the closure may move
    got, visemes = _voiced(openings, _cue(12, 13))
    assert all(g < SHUT for g in got[12:14]) and visemes.index("A") == 12 and visemes.count("A") == 2
    assert np.allclose(got[:12] + got[14:], openings[:12] + openings[14:])


def test_lips_already_shut_keep_the_videos_opening():
    openings = [0.2] * 30
    openings[12:14] = [0.004, 0.0]
    got, _ = _voiced(openings, _cue(12, 13))
    assert np.allclose(got, openings)


def test_two_closures_each_take_their_own_dip():
    openings = [0.25] * 40
    openings[8], openings[20] = 0.05, 0.03
    cues = (MouthCue(0.0, 0.33, "X"), MouthCue(0.33, 0.36, "A"), MouthCue(0.36, 0.59, "C"), MouthCue(0.59, 0.62, "A"),
            MouthCue(0.62, 1.4, "X"))  # frames 10 and 18
    got, visemes = _voiced(openings, cues)
    assert [k for k, v in enumerate(visemes) if v == "A"] == [8, 20]
    assert got[8] < SHUT and got[20] < SHUT and got[10] == pytest.approx(0.25)


def test_both_is_not_worse_than_video_against_the_tracked_mouth_on_obama2s(obama_track):
    from scipy.stats import spearmanr

    from toonvec.tracker.measures import mouth_ratio
    from toonvec.transform import track_poses
    from toonvec.voice.listen import listen

    model = load_model("male")
    heard = listen(obama_track.clip.path)
    assert any(c.value == "A" for c in heard.cues)  # he closes for an m, b or p: both has work to do
    found = [k for k, o in enumerate(obama_track.frames) if o.found]
    tracked = [mouth_ratio(obama_track.frames[k].points) for k in found]
    start = obama_track.frames[0].time
    video = [_opening(p.pose) for p in track_poses(obama_track, model)]
    both = [_opening(p.pose) for p in voiced_track(track_poses(obama_track, model), model, heard.cues,
                                                   jaw_share=JAW, start=start)]
    rho = {name: spearmanr([v[k] for k in found], tracked).statistic for name, v in (("video", video), ("both", both))}
    assert rho["both"] >= rho["video"] - 1e-9 and rho["video"] > 0.95, rho
