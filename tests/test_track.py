"""The tracker on real video (obama2s.mp4) and on clips made from it: faces, accuracy, pose, cuts."""

from __future__ import annotations

import math
import time
from pathlib import Path

import cv2
import numpy as np
import pytest

from toonvec.clip import open_clip
from toonvec.errors import NoFaceError, UsageError
from toonvec.tracker import FaceFix, Observation, Track, track_clip
from toonvec.tracker.dlib import DlibTracker, fix_from_landmarks
from toonvec.tracker.dlib.layout import DLIB_TO_NAMES, LEFT_EYE, RIGHT_EYE
from toonvec.tracker.dlib.pose import head_pose
from toonvec.tracker.names import BACKEND_NAMES, POINT_NAMES
from toonvec.tracker.pupils import locate_pupil, locate_pupils
from toonvec.tracker.smoothing import Smoothing, TrackSmoother
from toonvec.tracker.tracking import observe

#: The points the accuracy requirement names: eye corners, mouth corners, lid and lip middles.
KEY_POINTS = ("3.7", "3.8", "3.11", "3.12", "8.3", "8.4", "3.1", "3.2", "3.3", "3.4", "8.1", "8.2", "2.2", "2.3")


@pytest.fixture(scope="session")
def obama_raw(obama_clip: Path) -> Track:
    """The clip tracked without smoothing (the tracker's own output)."""
    return track_clip(obama_clip, smoothing=False)


@pytest.fixture(scope="session")
def obama_track(obama_clip: Path) -> Track:
    """The clip tracked with the default smoothing, as users get it."""
    return track_clip(obama_clip)


@pytest.fixture(scope="session")
def obama_frame(obama_clip: Path) -> np.ndarray:
    """Frame 30: the speaker, frontal, mid-sentence."""
    with open_clip(obama_clip) as clip:
        for frame in clip:
            if frame.index == 30:
                return frame.image
    raise AssertionError("frame 30 missing")


def _face_crop(frame: np.ndarray) -> np.ndarray:
    """A 720x720 crop around the speaker's face (cheap clips for the synthetic tests)."""
    return frame[40:760, 560:1280].copy()


def _key_errors(track: Track, reference: np.ndarray) -> np.ndarray:
    """Per face frame and key point: distance to the reference in inter-ocular distances.

    The inter-ocular distance is the one 300-W (the landmark model's training set) normalises
    by: between the outer eye corners, dlib points 36 and 45 (Sagonas et al., 300 Faces
    In-the-Wild Challenge, 2013/2016).
    """
    rows = []
    for obs in track.frames:
        if not obs.found:
            continue
        ref = reference[obs.index]
        iod = float(np.hypot(*(ref[36] - ref[45])))
        rows.append([np.hypot(*(np.array(obs.points[k]) - ref[list(DLIB_TO_NAMES[k])].mean(axis=0))) / iod
                     for k in KEY_POINTS])
    return np.array(rows)


# --- the real clip --------------------------------------------------------------------------

def test_faces_exactly_where_the_speaker_is(obama_track: Track) -> None:
    found = [obs.found for obs in obama_track.frames]
    assert [obs.index for obs in obama_track.frames] == list(range(60))
    assert not any(found[:13]), "the title card has no face"
    assert all(found[13:]), [i for i in range(13, 60) if not found[i]]
    assert obama_track.clip.frame_count == 60 and obama_track.clip.fps == pytest.approx(29.97)


def test_missing_frames_are_not_invented(obama_track: Track) -> None:
    for obs in obama_track.frames[:13]:
        assert obs == Observation.missing(obs.index, obs.time)


def test_accuracy_against_the_reference(obama_raw: Track, obama_reference: Path) -> None:
    """Key points within 3 % of the inter-ocular distance on >= 95 % of the face frames.

    Stricter than the requirement's per-point reading: a frame counts only when *all* key
    points are within. Frames 13-14 fade in from black and are the expected misses.
    """
    errors = _key_errors(obama_raw, np.load(obama_reference))
    assert len(errors) == 47
    good = errors.max(axis=1) < 0.03
    assert good.mean() >= 0.95, np.round(errors.max(axis=1) * 100, 1)


def test_smoothing_keeps_the_accuracy(obama_track: Track, obama_reference: Path) -> None:
    """Default smoothing adds little lag: each key point still within 3 % on >= 90 % of frames."""
    errors = _key_errors(obama_track, np.load(obama_reference))
    per_point = (errors < 0.03).mean(axis=0)
    assert per_point.min() >= 0.9, dict(zip(KEY_POINTS, np.round(per_point, 2)))
    assert np.median(errors) < 0.015


def test_point_names_and_sides(obama_track: Track) -> None:
    """Left/right are the subject's: the subject's right eye is on the image's left."""
    for obs in obama_track.frames[13:]:
        p = obs.points
        assert set(p) == set(POINT_NAMES) and len(obs.landmarks) == 68
        x = {name: xy[0] for name, xy in p.items()}
        y = {name: xy[1] for name, xy in p.items()}
        assert x["3.8"] < x["3.12"] < x["3.11"] < x["3.7"]  # eye corners, image left to right
        assert x["4.6"] < x["4.2"] < x["4.1"] < x["4.5"]  # brows
        assert x["8.4"] < x["8.9"] < x["8.1"] < x["8.10"] < x["8.3"]  # mouth
        assert x["9.2"] < x["9.4"] < x["9.15"] < x["9.5"] < x["9.1"]  # nose bottom
        assert x["10.10"] < x["2.1"] < x["10.9"] and x["2.14"] < x["2.1"] < x["2.13"]  # contour
        assert y["3.2"] < y["3.4"] and y["3.1"] < y["3.3"]  # upper lid above lower lid
        assert y["4.4"] < y["3.2"] and y["4.3"] < y["3.1"]  # brows above the eyes
        assert y["8.1"] < y["2.2"] <= y["2.3"] + 1.0 and y["2.3"] < y["8.2"]  # lips (a closed mouth: 2.2 ~ 2.3)
        assert y["9.3"] < y["8.1"] < y["2.1"]
        assert x["3.8"] < x["3.6"] < x["3.12"] and x["3.11"] < x["3.5"] < x["3.7"]  # pupils in their eyes
        assert 0.0 < obs.confidence <= 1.0


def test_pose_is_plausible_and_smooth(obama_track: Track) -> None:
    face = [obs for obs in obama_track.frames if obs.found]
    yaw = np.array([obs.yaw for obs in face])
    roll = np.array([obs.roll for obs in face])
    pitch = np.array([obs.pitch for obs in face])
    assert np.abs(yaw).max() < 25 and np.abs(roll).max() < 15 and np.abs(pitch).max() < 25
    # A talking head turns smoothly: no frame-to-frame jumps once the face is established.
    assert np.abs(np.diff(yaw[3:])).max() < 2.0


def test_pupils_found_by_darkness_not_by_eye_centre(obama_raw: Track, obama_frame: np.ndarray) -> None:
    obs = obama_raw.frames[30]
    landmarks = np.array(obs.landmarks)
    centre_r = landmarks[list(RIGHT_EYE)].mean(axis=0)
    eyes = landmarks[list(LEFT_EYE)], landmarks[list(RIGHT_EYE)]
    _, (rx, ry), confidence = locate_pupils(obama_frame, *eyes)
    assert confidence > 0.5
    # The speaker looks slightly to the image's left of his eye centres, by a pixel or three.
    assert 0.5 < math.hypot(rx - centre_r[0], ry - centre_r[1]) < 10
    started = time.perf_counter()
    for _ in range(100):
        locate_pupils(obama_frame, *eyes)
    per_eye = (time.perf_counter() - started) / 200
    assert per_eye < 1e-3, f"{per_eye * 1e3:.2f} ms per eye"


# --- pupils, pose and tracking on controlled input ---------------------------------------

def _synthetic_eye(pupil: tuple[int, int], opening: float = 16.0) -> tuple[np.ndarray, np.ndarray]:
    image = np.full((60, 100), 150, np.uint8)
    cv2.ellipse(image, (50, 30), (30, int(opening / 2)), 0, 0, 360, 235, -1)  # sclera
    cv2.circle(image, pupil, 7, 40, -1)  # iris and pupil
    image = cv2.GaussianBlur(image, (3, 3), 0)
    h = opening / 2 * math.sin(math.pi / 3)
    eye = np.array([(20, 30), (35, 30 - h), (65, 30 - h), (80, 30), (65, 30 + h), (35, 30 + h)], float)
    return image, eye


@pytest.mark.parametrize("pupil", [(50, 30), (40, 31), (62, 29)])
def test_pupil_on_a_drawn_eye(pupil: tuple[int, int]) -> None:
    image, eye = _synthetic_eye(pupil)
    (x, y), confidence = locate_pupil(image, eye)
    assert confidence > 0.5
    assert math.hypot(x - pupil[0], y - pupil[1]) < 2.0


def test_closed_eye_falls_back_to_its_centre() -> None:
    image, eye = _synthetic_eye((40, 30), opening=2.0)
    (x, y), confidence = locate_pupil(image, eye)
    assert confidence == 0.0 and (x, y) == pytest.approx(tuple(eye.mean(axis=0)))


def test_pose_signs(obama_raw: Track) -> None:
    base = np.array(obama_raw.frames[30].landmarks)
    yaw0, pitch0, roll0 = head_pose(base)
    centre = base.mean(axis=0)
    angle = math.radians(10)  # clockwise on screen (y down)
    rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    turned = (base - centre) @ rot.T + centre
    assert head_pose(turned)[2] == pytest.approx(roll0 + 10, abs=0.01)
    assert head_pose(turned)[0] == pytest.approx(yaw0, abs=0.01)  # roll does not leak into yaw
    nose_right = base.copy()
    nose_right[27:36, 0] += 10  # the nose moves towards the image's right: yaw grows
    assert head_pose(nose_right)[0] > yaw0 + 2
    nose_down = base.copy()
    nose_down[30, 1] += 8  # the nose tip drops: the head nods down
    assert head_pose(nose_down)[1] > pitch0 + 2


def _noisy_still(frame: np.ndarray, count: int, seed: int = 0) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    crop = _face_crop(frame).astype(np.int16)
    return [np.clip(crop + rng.integers(-4, 5, crop.shape), 0, 255).astype(np.uint8) for _ in range(count)]


def test_still_head_yaw_jitter(obama_frame: np.ndarray) -> None:
    """A still head with sensor noise: smoothed yaw moves well under 1 degree per frame."""
    tracker, smoother = DlibTracker(), TrackSmoother(Smoothing())
    frames = [smoother(observe(i, i / 30, img, tracker.observe(img))) for i, img in
              enumerate(_noisy_still(obama_frame, 40))]
    assert all(obs.found for obs in frames)
    steps = np.abs(np.diff([obs.yaw for obs in frames]))[5:]
    assert steps.max() < 0.5 and steps.mean() < 0.2, steps


def test_calibrated_box_does_not_shrink(obama_frame: np.ndarray) -> None:
    """Tracking keeps the face's framing over many frames: no drift, and it settles."""
    tracker = DlibTracker(redetect_every=10**6)  # only the confirmations after 1, 2, 4 ... frames
    tracker.CUT_CORRELATION = -2.0  # never suspect a cut: test the box calibration alone
    sizes = []
    for img in _noisy_still(obama_frame, 80, seed=1):
        fix = tracker.observe(img)
        assert fix is not None
        sizes.append(fix.box[2] - fix.box[0])
    settled = sizes[20:]
    assert max(settled) / min(settled) < 1.06, settled
    assert abs(np.mean(sizes[-20:]) / sizes[0] - 1) < 0.08, (sizes[0], sizes[-20:])


def _write_sequence(folder: Path, images: list[np.ndarray]) -> str:
    folder.mkdir(exist_ok=True)
    for i, image in enumerate(images):
        cv2.imwrite(str(folder / f"{i:03d}.png"), image)
    return str(folder / "%03d.png")


def test_cut_to_another_place_and_to_no_face(tmp_path: Path, obama_frame: np.ndarray) -> None:
    """A shot cut moves the face; a cut to an empty shot loses it at once, nothing invented."""
    face = cv2.resize(_face_crop(obama_frame), (360, 360), interpolation=cv2.INTER_AREA)
    empty = np.full((400, 900, 3), 90, np.uint8)
    left, right = empty.copy(), empty.copy()
    left[20:380, 20:380] = face
    right[20:380, 520:880] = face
    images = [left] * 6 + [right] * 6 + [empty] * 3 + [left] * 3
    track = track_clip(_write_sequence(tmp_path / "cut", images), smoothing=False)
    found = [obs.found for obs in track.frames]
    assert found == [True] * 12 + [False] * 3 + [True] * 3
    nose_x = [obs.points["9.3"][0] if obs.found else None for obs in track.frames]
    assert all(x < 450 for x in nose_x[:6]) and all(x > 450 for x in nose_x[6:12]), nose_x
    assert all(x < 450 for x in nose_x[15:])


def test_face_index_picks_another_face(tmp_path: Path, obama_frame: np.ndarray) -> None:
    face = _face_crop(obama_frame)
    canvas = np.full((480, 960, 3), 120, np.uint8)
    canvas[30:450, 20:440] = cv2.resize(face, (420, 420), interpolation=cv2.INTER_AREA)  # larger, left
    canvas[110:410, 600:900] = cv2.resize(face, (300, 300), interpolation=cv2.INTER_AREA)  # smaller, right
    pattern = _write_sequence(tmp_path / "two", [canvas] * 4)
    for index, side in ((0, "left"), (1, "right")):
        track = track_clip(pattern, face=index, smoothing=False)
        xs = [obs.points["9.3"][0] for obs in track.frames]
        assert len(xs) == 4 and all(obs.found for obs in track.frames)
        assert all((x < 480) if side == "left" else (x > 480) for x in xs), (index, xs)
    with pytest.raises(NoFaceError, match="face 2"):
        track_clip(pattern, face=2)
    with pytest.raises(UsageError):
        track_clip(pattern, face=-1)


def test_still_image_is_a_one_frame_track(tmp_path: Path, obama_frame: np.ndarray) -> None:
    path = tmp_path / "still.jpg"
    cv2.imwrite(str(path), obama_frame)
    track = track_clip(path)
    assert len(track.frames) == 1 and track.frames[0].found and track.clip.fps == 0.0
    assert track.clip.frame_count == 1


def test_no_face_anywhere_is_no_face_error(tmp_path: Path) -> None:
    images = [np.full((120, 160, 3), 40 * i, np.uint8) for i in range(3)]
    with pytest.raises(NoFaceError) as info:
        track_clip(_write_sequence(tmp_path / "empty", images))
    assert info.value.path is not None and "empty" in info.value.path


def test_time_window(obama_clip: Path) -> None:
    track = track_clip(obama_clip, start=1.0, end=1.5, smoothing=False)
    times = [obs.time for obs in track.frames]
    assert min(times) >= 1.0 and max(times) <= 1.5 and len(times) == 15
    assert track.frames[0].index == 30 and all(obs.found for obs in track.frames)
    with pytest.raises(NoFaceError, match="between"):
        track_clip(obama_clip, end=0.3)
    with pytest.raises(UsageError):
        track_clip(obama_clip, start=2.0, end=1.0)


def test_partial_clip_keeps_its_frames_with_a_warning(tmp_path: Path, obama_frame: np.ndarray) -> None:
    path = tmp_path / "talk.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 30.0, (720, 720))
    for image in _noisy_still(obama_frame, 20):
        writer.write(image)
    writer.release()
    data = path.read_bytes()
    cut = tmp_path / "cut.avi"
    cut.write_bytes(data[: len(data) // 2])
    from toonvec.errors import ClipError

    with pytest.raises(ClipError) as info:
        track_clip(cut)
    assert info.value.frame is not None and info.value.path == str(cut)
    with pytest.warns(UserWarning, match="keeping"):
        track = track_clip(cut, partial=True)
    assert 0 < len(track.frames) < 20 and all(obs.found for obs in track.frames)
    assert len(track.warnings) == 1 and str(cut) in track.warnings[0]


# --- the backend seam -----------------------------------------------------------------------

def test_dlib_layout_names_every_backend_point() -> None:
    assert tuple(DLIB_TO_NAMES) == BACKEND_NAMES
    assert all(1 <= len(indices) <= 2 and all(0 <= i < 68 for i in indices) for indices in DLIB_TO_NAMES.values())


def test_dlib_fix_is_named(obama_raw: Track) -> None:
    landmarks = np.array(obama_raw.frames[30].landmarks)
    fix = fix_from_landmarks(landmarks, (0.0, 0.0, 10.0, 10.0), 0.75, detected=True)
    assert tuple(fix.points) == BACKEND_NAMES
    assert fix.left_eye.shape == fix.right_eye.shape == (6, 2) and fix.rigid.shape == (31, 2)
    assert (fix.yaw, fix.pitch, fix.roll) == head_pose(landmarks)
    assert fix.left_eye[:, 0].mean() > fix.right_eye[:, 0].mean()  # the subject's left is the image's right


def test_pupil_finder_wants_a_corner_to_corner_contour() -> None:
    image, eye = _synthetic_eye((50, 30))
    with pytest.raises(ValueError, match="even number"):
        locate_pupil(image, eye[:5])
    (x, y), confidence = locate_pupil(image, eye[[0, 1, 3, 5]])  # 4 points: corner, lid, corner, lid
    assert confidence > 0.5 and math.hypot(x - 50, y - 30) < 2.0


class _StillBackend:
    """Another backend: a fixed face on every frame, in its own 4-point eye layout."""

    history = 0

    def __init__(self) -> None:
        self.points = {name: (100.0 + 3.0 * k, 80.0 + 2.0 * (k % 5)) for k, name in enumerate(BACKEND_NAMES)}
        self.eyes = (np.array([(150.0, 60.0), (160.0, 55.0), (170.0, 60.0), (160.0, 65.0)]),
                     np.array([(110.0, 60.0), (120.0, 55.0), (130.0, 60.0), (120.0, 65.0)]))
        self.resets = 0

    def observe(self, image: np.ndarray) -> FaceFix:
        rigid = np.array([self.points[name] for name in BACKEND_NAMES[:8]])
        return FaceFix(self.points, *self.eyes, rigid, 1.0, 2.0, 3.0, 0.5, (90.0, 40.0, 220.0, 200.0),
                       np.zeros((3, 2)))

    def track_back(self, images: list[np.ndarray]) -> list[FaceFix]:
        return []

    def reset(self) -> None:
        self.resets += 1


def test_any_backend_that_names_its_points_can_track(tmp_path: Path) -> None:
    backend = _StillBackend()
    pattern = _write_sequence(tmp_path / "flat", [np.full((240, 320, 3), 128, np.uint8)] * 3)
    track = track_clip(pattern, tracker=backend)
    assert backend.resets == 1 and [obs.found for obs in track.frames] == [True] * 3
    for obs in track.frames:
        assert set(obs.points) == set(POINT_NAMES) and len(obs.landmarks) == 3 and len(obs.rigid) == 8
        assert obs.points["3.8"] == pytest.approx(backend.points["3.8"])
        # A flat picture has no dark pupil: each falls back to its eye's centre.
        assert obs.points["3.5"] == pytest.approx((160.0, 60.0)) and obs.points["3.6"] == pytest.approx((120.0, 60.0))
        assert obs.eye_distance == pytest.approx(40.0)
        assert (obs.yaw, obs.pitch, obs.roll, obs.confidence) == pytest.approx((1.0, 2.0, 3.0, 0.5))


def test_decoding_stops_at_the_frame_limit(obama_clip) -> None:
    """A clip with more frames than allowed stops while it is decoded, whatever its header said."""
    from toonvec.errors import UsageError

    with pytest.raises(UsageError, match="more than 20 frames"):
        track_clip(obama_clip, max_frames=20)
