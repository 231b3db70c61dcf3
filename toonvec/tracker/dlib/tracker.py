"""The dlib backend: HOG face detection plus the 68-point shape predictor, as a tracker.

Its fixes are named (:func:`fix_from_landmarks`): nothing outside this package indexes the 68
points, which the fix carries only as an opaque raw record.

Per frame the cost is what matters (a clip should track at close to decoding speed), so:

* **Search** (no face yet, or lost): the HOG detector runs on the whole frame downscaled to
  ``detect_width`` pixels (it finds faces down to about 50 px there, a tenth of the frame),
  and on every fourth search that finds nothing, at twice the width (a face down to a
  fifteenth or so).
  Landmarks are always predicted on the full frame.
  Searching is the costliest step (about 10 ms on 1080p), so while no face is in view it runs
  on every ``search_every``-th frame only; when it finds a face, :meth:`DlibTracker.track_back`
  follows that face backwards through the frames skipped since the last search (the caller
  keeps them, see :attr:`DlibTracker.history`), so no frame with a face is missed.
  The first frames after a face is found are re-detected sooner (after 1, 2, 4 ... frames):
  a first detection is often on a poor frame (a fade-in, motion blur).
* **Track**: the box for this frame is predicted from the previous frame's landmarks, using a
  box *calibrated at detection*: the detector box's offset and size relative to the rigid
  landmarks (brows, eyes, nose) it produced. dlib's predictor was trained on detector boxes,
  so feeding it the bounding box of its own landmarks instead makes the face shrink away
  within a few dozen frames; the calibrated box keeps the detector's framing.
* **Re-detect** every ``redetect_every`` frames in a crop around the face (cheap: the crop is
  downscaled like the search image, the face at most 160 px), and at once when the landmarks
  jump or the face's patch stops correlating with the last frame's (a shot cut). The detection there re-calibrates the box and
  refreshes the confidence; two misses in a row, or a detection elsewhere, mean the face was
  lost and the tracker searches the whole frame again in the same frame. The calibration is
  the running mean over the run's detections (HOG quantises each box to its 8-pixel cells).

Which face: the tracker follows one face. At the first detection the faces are ranked by box
area (largest first) and ``face`` picks one (0 = largest); from then on the same face is
followed by overlap with its predicted box. After a loss it prefers a face overlapping the
last known box, else ranks again.

The model file is dlib's 68-point predictor from ``face_recognition_models`` (offline), loaded
lazily, once per tracker, or handed to it loaded (``models=``, see ``models.py``: a batch worker
loads it once for all its clips). It was trained on iBUG 300-W, whose images are licensed for
non-commercial research only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import cv2
import numpy as np

from toonvec.errors import UsageError
from toonvec.tracker.backend import Box, FaceFix
from toonvec.tracker.dlib.framing import Calibration, GreyCrop, iou
from toonvec.tracker.dlib.layout import (
    LANDMARK_COUNT,
    LEFT_EYE,
    RIGHT_EYE,
    RIGID,
    inter_ocular,
    named_points,
)
from toonvec.tracker.dlib.models import DlibModels, load_models
from toonvec.tracker.dlib.pose import head_pose


@dataclass(slots=True)
class _Follow:
    """What the tracker knows of the face it follows, as one value: :meth:`DlibTracker.track_back`
    steps back on a copy and puts the original back whole."""

    landmarks: np.ndarray | None = None  # the last frame's 68 points; None while searching
    last_box: Box | None = None
    calibration: Calibration | None = None
    since_detect: int = 0  # frames since the last detection confirmed the face
    misses: int = 0  # re-detections in a row that found nothing
    run_detections: int = 0  # detections since the face was (re)acquired
    confidence: float = 0.0
    thumb: np.ndarray | None = None  # the last frame's face patch, for the cut check
    acquired: bool = False  # a face was followed at some point of this clip
    since_search: int = 0  # frames since the last whole-frame search
    fruitless_searches: int = 0  # searches in a row that found nothing


def fix_from_landmarks(landmarks: np.ndarray, box: Box, confidence: float, *, detected: bool) -> FaceFix:
    """The named fix for 68 dlib landmarks: named points, eye contours, rigid points, pose."""
    return FaceFix(named_points(landmarks), landmarks[list(LEFT_EYE)], landmarks[list(RIGHT_EYE)],
                   landmarks[list(RIGID)], *head_pose(landmarks), confidence, box, landmarks, detected)


def _score_to_confidence(score: float) -> float:
    """HOG SVM margin to 0..1: 0.5 at margin -0.5 (the weakest we accept), ~0.98 at 2."""
    return 1.0 / (1.0 + math.exp(-1.5 * (score + 0.5)))


class DlibTracker:
    """dlib 68-point landmarks on a stream of frames; see the module docstring for the method."""

    #: Expand the face box by this fraction on each side for the re-detection crop (the box is
    #: already where this frame's face is expected, so a small margin suffices; HOG's cost
    #: grows with the crop's area).
    CROP_MARGIN = 0.35
    #: Largest face width (px) in the re-detection crop; below it the crop keeps the search's
    #: scale, so both detections see the face at the same HOG pyramid level and agree on the box.
    CROP_FACE_WIDTH = 160.0
    #: HOG margin accepted when re-detecting a face we already follow (the crop rules out clutter).
    REDETECT_THRESHOLD = -0.5
    #: Landmarks that move more than this (inter-ocular distances) in one frame trigger a re-detect.
    JUMP = 0.35
    #: Correlation between the face patch now and one frame ago below which a cut is suspected
    #: (a fade or a lighting change keeps the correlation high; a different picture does not).
    CUT_CORRELATION = 0.6
    #: Smallest weight a new detection gets in the box calibration (a running mean until then).
    CALIBRATION_MEMORY = 0.1
    #: Grey-level spread below which a frame is blank (black between shots): no search needed.
    FLAT_FRAME = 2.0
    #: Face width (pixels) a re-detection crop is never scaled below: HOG finds faces down to about 50.
    MIN_DETECT_FACE = 64
    #: The finer search pass looks at this many times ``detect_width`` (every ``small_face_every``-th search).
    SMALL_FACE_FACTOR = 2
    #: Margin around the box (fraction of its size) of the grey crop the predictor works on.
    PREDICT_MARGIN = 0.15
    #: HOG and the predictor see grey levels only, so ``track_clip`` decodes grey frames for it.
    grey = True

    def __init__(self, *, face: int = 0, detect_width: int = 480, redetect_every: int = 15,
                 search_every: int = 5, detect_threshold: float = 0.0, model_path: str | None = None,
                 box_scales: tuple[float, ...] = (1.0,), small_face_every: int = 4,
                 models: DlibModels | None = None) -> None:
        if face < 0:
            raise UsageError(f"face index must be 0 or more, not {face}")
        if detect_width < 80:
            raise UsageError(f"detect width must be at least 80 pixels, not {detect_width}")
        if redetect_every < 1 or search_every < 1:
            raise UsageError("re-detection and search intervals must be at least 1 frame")
        if not box_scales or not all(0.5 <= k <= 2.0 for k in box_scales):
            raise UsageError(f"box scales must be between 0.5 and 2, not {box_scales}")
        self.face = face
        self.detect_width = detect_width
        self.redetect_every = redetect_every
        self.search_every = search_every
        self.box_scales = tuple(float(k) for k in box_scales)
        if small_face_every < 1:
            raise UsageError(f"the small-face search interval must be at least 1, not {small_face_every}")
        self.small_face_every = small_face_every
        self.detect_threshold = detect_threshold
        self._model_path = model_path
        self._models = models
        self.reset()

    @classmethod
    def for_clip(cls, frame_count: int, *, face: int = 0, models: DlibModels | None = None) -> DlibTracker:
        """The tracker ``track_clip`` uses for a clip of ``frame_count`` frames: a still image
        gets one search, so it is the thorough one."""
        return cls(face=face, small_face_every=1 if frame_count <= 1 else 4, models=models)

    @property
    def history(self) -> int:
        """How many face-less frames before a new face :meth:`track_back` may be given: all
        since the last thorough search, since a small face can only have been missed there."""
        return self.search_every * self.small_face_every - 1

    # --- lifecycle --------------------------------------------------------------------------

    def reset(self) -> None:
        """Forget the face followed so far (a new clip)."""
        self._state = _Follow(since_search=self.search_every)  # search on the very first frame

    def _load(self) -> None:
        """Load the detector and the predictor model on first use, unless they were handed over."""
        if self._models is None:
            self._models = load_models(self._model_path)

    # --- the per-frame step -----------------------------------------------------------------

    def observe(self, image: np.ndarray) -> FaceFix | None:
        """Landmarks of the followed face in this BGR or grey frame, or None when there is none."""
        self._load()
        if self._state.landmarks is not None and self._state.calibration is not None:
            fix = self._track(image)
            if fix is not None:
                return fix
            self._state.landmarks = None  # lost: search this same frame
            self._state.since_search = self.search_every
        self._state.since_search += 1
        if self._state.since_search < self.search_every:
            return None
        self._state.since_search = 0
        return self._search(image)

    def search(self, image: np.ndarray) -> FaceFix | None:
        """A thorough search of this frame now, whatever the schedule: for the clip's last frame,
        which no later search would see (a face only there was missed between two searches)."""
        self._load()
        self._state.since_search = 0
        self._state.fruitless_searches = self.small_face_every - 1  # this one goes to twice the width too
        return self._search(image)

    def track_back(self, images: list[np.ndarray]) -> list[FaceFix]:
        """Follow the face just found backwards through ``images`` (newest first).

        Returns the fixes for the leading images that show the face, and stops at the first
        that does not. The forward state (what :meth:`observe` continues from) is unchanged.
        """
        if self._state.landmarks is None or not images:
            return []
        saved = self._state
        # Step back on a copy, re-detecting on every step; the forward state is put back whole.
        self._state = replace(saved, since_detect=0, run_detections=1)
        fixes: list[FaceFix] = []
        try:
            for image in images:
                fix = self._track(image)
                if fix is None:
                    break
                fixes.append(fix)
        finally:
            self._state = saved
        return fixes

    def _search(self, image: np.ndarray) -> FaceFix | None:
        """Look for faces in the whole frame at ``detect_width``; on every ``small_face_every``-th
        search that finds none, also at twice that width, for faces down to about a fifteenth
        of the frame's width. The finer pass costs about four times as much, so it runs
        rarely; the frames skipped meanwhile are tracked back once the face is found."""
        height, width = image.shape[:2]
        full = image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
        boxes: list[Box] = []
        scores: list[float] = []
        self._state.fruitless_searches += 1
        widths = [self.detect_width]
        if self._state.fruitless_searches % self.small_face_every == 0:
            widths.append(self.SMALL_FACE_FACTOR * self.detect_width)
        for detect_width in widths:
            scale = min(1.0, detect_width / width)
            gray = full
            if scale < 1.0:
                gray = cv2.resize(full, (max(1, round(width * scale)), max(1, round(height * scale))),
                                  interpolation=cv2.INTER_AREA)
            if float(cv2.meanStdDev(gray)[1][0, 0]) < self.FLAT_FRAME:
                return None  # a black or flat frame (a fade, a blank) cannot show a face
            found, scores = self._detect(gray, self.detect_threshold)
            boxes = [(x0 / scale, y0 / scale, x1 / scale, y1 / scale) for x0, y0, x1, y1 in found]
            if boxes or scale == 1.0:
                break
        choice = self._choose(boxes)
        if choice is None:
            self._state.thumb = None
            return None
        box = boxes[choice]
        self._state.fruitless_searches = 0
        crop = GreyCrop(image, box, self.PREDICT_MARGIN)
        landmarks = self._predict(crop, box)
        self._state.calibration = Calibration.measure(box, landmarks)
        self._state.acquired = True
        self._state.run_detections = 0
        return self._accept(crop, box, landmarks, scores[choice], detected=True)

    def _choose(self, boxes: list[Box]) -> int | None:
        """Which detection is our face: overlap with the last known one, else rank by size."""
        if not boxes:
            return None
        if self._state.last_box is not None:
            overlaps = [iou(b, self._state.last_box) for b in boxes]
            best = int(np.argmax(overlaps))
            if overlaps[best] > 0.3:
                return best
        if self._state.acquired and self._state.last_box is not None:
            # We followed a face before: take the one nearest to where it was, not a rank
            # that a new crowd would reshuffle.
            cx, cy = (self._state.last_box[0] + self._state.last_box[2]) / 2, (self._state.last_box[1] + self._state.last_box[3]) / 2
            return min(range(len(boxes)), key=lambda i: math.hypot((boxes[i][0] + boxes[i][2]) / 2 - cx,
                                                                  (boxes[i][1] + boxes[i][3]) / 2 - cy))
        if self.face >= len(boxes):
            return None  # not enough faces (yet) for the one asked for
        by_size = sorted(range(len(boxes)), key=lambda i: -(boxes[i][2] - boxes[i][0]) * (boxes[i][3] - boxes[i][1]))
        return by_size[self.face]

    def _track(self, image: np.ndarray) -> FaceFix | None:
        """One step from the previous landmarks; None when the face is gone."""
        assert self._state.landmarks is not None and self._state.calibration is not None
        box = self._state.calibration.box_for(self._state.landmarks)
        crop = GreyCrop(image, box, self.PREDICT_MARGIN)
        self._state.since_detect += 1
        thumb = crop.thumbnail(box)  # this frame's face patch: compared with the last, then kept
        cut = self._patch_changed(thumb)
        # Right after acquiring a face, confirm it sooner (after 1, 2, 4 ... frames): the
        # first detection is often on a poor frame (a fade-in, motion blur).
        due = min(self.redetect_every, 1 << min(max(self._state.run_detections - 1, 0), 16))
        if cut or self._state.since_detect >= due:
            found = self._redetect(image, box)
            if found is None:
                self._state.misses += 1
                if cut or self._state.misses >= 2:
                    return None
            else:
                detected_box, score = found
                # The detection confirms the face and refines the calibration (from the next
                # frame on): a running mean over this run's detections (HOG quantises each box
                # to its cells), slowly forgetting the oldest. The landmarks still come from
                # the tracked box, so a re-detection does not make them jump.
                landmarks = self._predict(crop, box)
                weight = max(1.0 / (self._state.run_detections + 1), self.CALIBRATION_MEMORY)
                self._state.calibration = self._state.calibration.blend(Calibration.measure(detected_box, landmarks), weight)
                return self._accept(crop, box, landmarks, score, detected=True, thumb=thumb)
        landmarks = self._predict(crop, box)
        previous = self._state.landmarks
        unit = max(inter_ocular(previous), 1.0)
        if float(np.abs(landmarks[list(RIGID)] - previous[list(RIGID)]).max()) > self.JUMP * unit:
            found = self._redetect(image, box)
            if found is None:
                return None
            box, score = found
            crop = GreyCrop(image, box, self.PREDICT_MARGIN)
            landmarks = self._predict(crop, box)
            self._state.calibration = Calibration.measure(box, landmarks)
            return self._accept(crop, box, landmarks, score, detected=True)
        return self._accept(crop, box, landmarks, None, detected=False, thumb=thumb)

    def _accept(self, crop: GreyCrop, box: Box, landmarks: np.ndarray, score: float | None,
                *, detected: bool, thumb: np.ndarray | None = None) -> FaceFix:
        """Take the landmarks as this frame's; ``thumb`` is the box's patch if already made."""
        if detected:
            self._state.since_detect = 0
            self._state.misses = 0
            self._state.run_detections += 1
        if score is not None:
            self._state.confidence = _score_to_confidence(score)
        self._state.landmarks = landmarks
        self._state.last_box = box
        self._state.thumb = crop.thumbnail(box) if thumb is None else thumb
        return fix_from_landmarks(landmarks, box, self._state.confidence, detected=detected)

    # --- helpers ------------------------------------------------------------------------------

    def _detect(self, gray: np.ndarray, threshold: float) -> tuple[list[Box], list[float]]:
        rects, scores, _ = self._models.detector.run(gray, 0, threshold)  # type: ignore[union-attr]
        return [(float(r.left()), float(r.top()), float(r.right()), float(r.bottom())) for r in rects], list(scores)

    def _redetect(self, image: np.ndarray, box: Box) -> tuple[Box, float] | None:
        """Run HOG in a crop around ``box``; the detection overlapping it most, if any."""
        height, width = image.shape[:2]
        bw, bh = box[2] - box[0], box[3] - box[1]
        x0 = int(max(0, box[0] - self.CROP_MARGIN * bw))
        y0 = int(max(0, box[1] - self.CROP_MARGIN * bh))
        x1 = int(min(width, box[2] + self.CROP_MARGIN * bw))
        y1 = int(min(height, box[3] + self.CROP_MARGIN * bh))
        if x1 - x0 < 8 or y1 - y0 < 8:
            return None
        # Downscaled like the search image, but never below what HOG still finds, nor above
        # CROP_FACE_WIDTH: a small face in a large frame must stay detectable.
        face_floor = self.MIN_DETECT_FACE / max(bw, 1.0)
        scale = min(1.0, max(self.detect_width / width, face_floor), self.CROP_FACE_WIDTH / max(bw, 1.0))
        patch = image[y0:y1, x0:x1]
        gray = np.ascontiguousarray(patch) if patch.ndim == 2 else cv2.cvtColor(patch, cv2.COLOR_BGR2GRAY)
        if scale < 1.0:
            gray = cv2.resize(gray, (max(1, round((x1 - x0) * scale)), max(1, round((y1 - y0) * scale))),
                              interpolation=cv2.INTER_AREA)
        boxes, scores = self._detect(gray, self.REDETECT_THRESHOLD)
        best, best_iou = None, 0.3
        for (bx0, by0, bx1, by1), score in zip(boxes, scores):
            candidate = (bx0 / scale + x0, by0 / scale + y0, bx1 / scale + x0, by1 / scale + y0)
            overlap = iou(candidate, box)
            if overlap > best_iou:
                best, best_iou = (candidate, score), overlap
        return best

    def _predict(self, crop: GreyCrop, box: Box) -> np.ndarray:
        """68 landmarks for ``box``: the mean of the predictions for each of ``box_scales``.

        dlib's answer moves by about 1 % of the face when its box does; averaging two boxes a
        little smaller and larger than the calibrated one halves that sensitivity (measured on
        the test clip: the worst key point of a well-lit frame went from 3.3 % to 2.4 % of
        the inter-ocular distance from the reference).
        """
        x0, y0 = crop.x0, crop.y0
        cx, cy = (box[0] + box[2]) / 2 - x0, (box[1] + box[3]) / 2 - y0
        half_w, half_h = (box[2] - box[0]) / 2, (box[3] - box[1]) / 2
        total = np.zeros((LANDMARK_COUNT, 2))
        for scale in self.box_scales:
            w, h = half_w * scale, half_h * scale
            rect = (round(cx - w), round(cy - h), round(cx + w), round(cy + h))
            points = self._models.predictor.predict(crop.gray, rect)  # type: ignore[union-attr]
            if points.shape != (LANDMARK_COUNT, 2):  # pragma: no cover - a different model file
                raise UsageError(f"the landmark model gives {points.shape[0]} points, not 68")
            total += points
        total /= len(self.box_scales)
        total += (x0, y0)
        return total

    def _patch_changed(self, now: np.ndarray | None) -> bool:
        """Whether the face's patch (``now``) stopped looking like last frame's (a cut, or the face left)."""
        if self._state.thumb is None:
            return False
        return now is None or float(now @ self._state.thumb) < self.CUT_CORRELATION
