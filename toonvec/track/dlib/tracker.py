"""The dlib backend: HOG face detection plus the 68-point shape predictor, as a tracker.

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
lazily, once per tracker. It was trained on iBUG 300-W, whose images are licensed for
non-commercial research only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np

from toonvec.errors import UsageError
from toonvec.track.backend import Box, FaceFix
from toonvec.track.landmarks import LANDMARK_COUNT, RIGID, inter_ocular


@dataclass(frozen=True, slots=True)
class _Calibration:
    """Detector box relative to the rigid landmarks: centre offset and size, in landmark-spread units."""

    dx: float
    dy: float
    width: float
    height: float

    @staticmethod
    def frame_of(landmarks: np.ndarray) -> tuple[np.ndarray, float]:
        rigid = landmarks[list(RIGID)]
        centre = rigid.mean(axis=0)
        spread = float(np.sqrt(((rigid - centre) ** 2).sum(axis=1).mean()))
        return centre, max(spread, 1e-6)

    @classmethod
    def measure(cls, box: Box, landmarks: np.ndarray) -> _Calibration:
        centre, spread = cls.frame_of(landmarks)
        x0, y0, x1, y1 = box
        return cls(((x0 + x1) / 2 - centre[0]) / spread, ((y0 + y1) / 2 - centre[1]) / spread,
                   (x1 - x0) / spread, (y1 - y0) / spread)

    def blend(self, other: _Calibration, weight: float) -> _Calibration:
        keep = 1.0 - weight
        return _Calibration(self.dx * keep + other.dx * weight, self.dy * keep + other.dy * weight,
                            self.width * keep + other.width * weight, self.height * keep + other.height * weight)

    def box_for(self, landmarks: np.ndarray) -> Box:
        centre, spread = self.frame_of(landmarks)
        cx, cy = centre[0] + self.dx * spread, centre[1] + self.dy * spread
        hw, hh = self.width * spread / 2, self.height * spread / 2
        return (cx - hw, cy - hh, cx + hw, cy + hh)


def _iou(a: Box, b: Box) -> float:
    ix = max(0.0, min(a[2], b[2]) - max(a[0], b[0]))
    iy = max(0.0, min(a[3], b[3]) - max(a[1], b[1]))
    inter = ix * iy
    union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
    return inter / union if union > 0 else 0.0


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

    def __init__(self, *, face: int = 0, detect_width: int = 480, redetect_every: int = 15,
                 search_every: int = 5, detect_threshold: float = 0.0, model_path: str | None = None,
                 box_scales: tuple[float, ...] = (1.0,), small_face_every: int = 4) -> None:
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
        self._detector: Any = None
        self._predictor: Any = None
        self.reset()

    @property
    def history(self) -> int:
        """How many face-less frames before a new face :meth:`track_back` may be given: all
        since the last thorough search, since a small face can only have been missed there."""
        return self.search_every * self.small_face_every - 1

    # --- lifecycle --------------------------------------------------------------------------

    def reset(self) -> None:
        """Forget the face followed so far (a new clip)."""
        self._landmarks: np.ndarray | None = None
        self._last_box: Box | None = None
        self._calibration: _Calibration | None = None
        self._since_detect = 0
        self._misses = 0
        self._run_detections = 0
        self._confidence = 0.0
        self._thumb: np.ndarray | None = None
        self._acquired = False
        self._since_search = self.search_every  # search on the very first frame
        self._fruitless_searches = 0

    def _load(self) -> None:
        """Load the detector and the predictor model once, on first use."""
        if self._predictor is not None:
            return
        import dlib

        path = self._model_path
        if path is None:
            import face_recognition_models

            path = face_recognition_models.pose_predictor_model_location()
        self._detector = dlib.get_frontal_face_detector()
        self._predictor = dlib.shape_predictor(path)

    # --- the per-frame step -----------------------------------------------------------------

    def observe(self, image: np.ndarray) -> FaceFix | None:
        """Landmarks of the followed face in this BGR frame, or None when there is none."""
        self._load()
        if self._landmarks is not None and self._calibration is not None:
            fix = self._track(image)
            if fix is not None:
                return fix
            self._landmarks = None  # lost: search this same frame
            self._since_search = self.search_every
        self._since_search += 1
        if self._since_search < self.search_every:
            return None
        self._since_search = 0
        return self._search(image)

    def track_back(self, images: list[np.ndarray]) -> list[FaceFix]:
        """Follow the face just found backwards through ``images`` (newest first).

        Returns the fixes for the leading images that show the face, and stops at the first
        that does not. The forward state (what :meth:`observe` continues from) is unchanged.
        """
        if self._landmarks is None or not images:
            return []
        saved = self._state()
        fixes: list[FaceFix] = []
        try:
            self._since_detect, self._run_detections = 0, 1  # re-detect on every step back
            for image in images:
                fix = self._track(image)
                if fix is None:
                    break
                fixes.append(fix)
        finally:
            self._restore(saved)
        return fixes

    _STATE = ("_landmarks", "_last_box", "_calibration", "_since_detect", "_misses", "_run_detections",
              "_confidence", "_thumb", "_acquired", "_since_search")

    def _state(self) -> dict[str, Any]:
        return {name: getattr(self, name) for name in self._STATE}

    def _restore(self, state: dict[str, Any]) -> None:
        for name, value in state.items():
            setattr(self, name, value)

    def _search(self, image: np.ndarray) -> FaceFix | None:
        """Look for faces in the whole frame at ``detect_width``; on every ``small_face_every``-th
        search that finds none, also at twice that width, for faces down to about a fifteenth
        of the frame's width. The finer pass costs about four times as much, so it runs
        rarely; the frames skipped meanwhile are tracked back once the face is found."""
        height, width = image.shape[:2]
        full = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
        boxes: list[Box] = []
        scores: list[float] = []
        self._fruitless_searches += 1
        widths = [self.detect_width]
        if self._fruitless_searches % self.small_face_every == 0:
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
            self._thumb = None
            return None
        box = boxes[choice]
        self._fruitless_searches = 0
        crop = _GreyCrop(image, box, self.PREDICT_MARGIN)
        landmarks = self._predict(crop, box)
        self._calibration = _Calibration.measure(box, landmarks)
        self._acquired = True
        self._run_detections = 0
        return self._accept(crop, box, landmarks, scores[choice], detected=True)

    def _choose(self, boxes: list[Box]) -> int | None:
        """Which detection is our face: overlap with the last known one, else rank by size."""
        if not boxes:
            return None
        if self._last_box is not None:
            overlaps = [_iou(b, self._last_box) for b in boxes]
            best = int(np.argmax(overlaps))
            if overlaps[best] > 0.3:
                return best
        if self._acquired and self._last_box is not None:
            # We followed a face before: take the one nearest to where it was, not a rank
            # that a new crowd would reshuffle.
            cx, cy = (self._last_box[0] + self._last_box[2]) / 2, (self._last_box[1] + self._last_box[3]) / 2
            return min(range(len(boxes)), key=lambda i: math.hypot((boxes[i][0] + boxes[i][2]) / 2 - cx,
                                                                  (boxes[i][1] + boxes[i][3]) / 2 - cy))
        if self.face >= len(boxes):
            return None  # not enough faces (yet) for the one asked for
        by_size = sorted(range(len(boxes)), key=lambda i: -(boxes[i][2] - boxes[i][0]) * (boxes[i][3] - boxes[i][1]))
        return by_size[self.face]

    def _track(self, image: np.ndarray) -> FaceFix | None:
        """One step from the previous landmarks; None when the face is gone."""
        assert self._landmarks is not None and self._calibration is not None
        box = self._calibration.box_for(self._landmarks)
        crop = _GreyCrop(image, box, self.PREDICT_MARGIN)
        self._since_detect += 1
        cut = self._patch_changed(crop, box)
        # Right after acquiring a face, confirm it sooner (after 1, 2, 4 ... frames): the
        # first detection is often on a poor frame (a fade-in, motion blur).
        due = min(self.redetect_every, 1 << min(max(self._run_detections - 1, 0), 16))
        if cut or self._since_detect >= due:
            found = self._redetect(image, box)
            if found is None:
                self._misses += 1
                if cut or self._misses >= 2:
                    return None
            else:
                detected_box, score = found
                # The detection confirms the face and refines the calibration (from the next
                # frame on): a running mean over this run's detections (HOG quantises each box
                # to its cells), slowly forgetting the oldest. The landmarks still come from
                # the tracked box, so a re-detection does not make them jump.
                landmarks = self._predict(crop, box)
                weight = max(1.0 / (self._run_detections + 1), self.CALIBRATION_MEMORY)
                self._calibration = self._calibration.blend(_Calibration.measure(detected_box, landmarks), weight)
                return self._accept(crop, box, landmarks, score, detected=True)
        landmarks = self._predict(crop, box)
        previous = self._landmarks
        unit = max(inter_ocular(previous), 1.0)
        if float(np.abs(landmarks[list(RIGID)] - previous[list(RIGID)]).max()) > self.JUMP * unit:
            found = self._redetect(image, box)
            if found is None:
                return None
            box, score = found
            crop = _GreyCrop(image, box, self.PREDICT_MARGIN)
            landmarks = self._predict(crop, box)
            self._calibration = _Calibration.measure(box, landmarks)
            return self._accept(crop, box, landmarks, score, detected=True)
        return self._accept(crop, box, landmarks, None, detected=False)

    def _accept(self, crop: _GreyCrop, box: Box, landmarks: np.ndarray, score: float | None,
                *, detected: bool) -> FaceFix:
        if detected:
            self._since_detect = 0
            self._misses = 0
            self._run_detections += 1
        if score is not None:
            self._confidence = _score_to_confidence(score)
        self._landmarks = landmarks
        self._last_box = box
        self._thumb = crop.thumbnail(box)
        return FaceFix(landmarks, box, self._confidence, detected)

    # --- helpers ------------------------------------------------------------------------------

    def _detect(self, gray: np.ndarray, threshold: float) -> tuple[list[Box], list[float]]:
        rects, scores, _ = self._detector.run(gray, 0, threshold)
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
        gray = cv2.cvtColor(image[y0:y1, x0:x1], cv2.COLOR_BGR2GRAY)
        if scale < 1.0:
            gray = cv2.resize(gray, (max(1, round((x1 - x0) * scale)), max(1, round((y1 - y0) * scale))),
                              interpolation=cv2.INTER_AREA)
        boxes, scores = self._detect(gray, self.REDETECT_THRESHOLD)
        best, best_iou = None, 0.3
        for (bx0, by0, bx1, by1), score in zip(boxes, scores):
            candidate = (bx0 / scale + x0, by0 / scale + y0, bx1 / scale + x0, by1 / scale + y0)
            overlap = _iou(candidate, box)
            if overlap > best_iou:
                best, best_iou = (candidate, score), overlap
        return best

    def _predict(self, crop: _GreyCrop, box: Box) -> np.ndarray:
        """68 landmarks for ``box``: the mean of the predictions for each of ``box_scales``.

        dlib's answer moves by about 1 % of the face when its box does; averaging two boxes a
        little smaller and larger than the calibrated one halves that sensitivity (measured on
        the test clip: the worst key point of a well-lit frame went from 3.3 % to 2.4 % of
        the inter-ocular distance from the reference).
        """
        import dlib

        x0, y0 = crop.x0, crop.y0
        cx, cy = (box[0] + box[2]) / 2 - x0, (box[1] + box[3]) / 2 - y0
        half_w, half_h = (box[2] - box[0]) / 2, (box[3] - box[1]) / 2
        total = np.zeros((LANDMARK_COUNT, 2))
        for scale in self.box_scales:
            w, h = half_w * scale, half_h * scale
            rect = dlib.rectangle(round(cx - w), round(cy - h), round(cx + w), round(cy + h))
            shape = self._predictor(crop.gray, rect)
            points = np.array([(p.x, p.y) for p in shape.parts()], dtype=np.float64)
            if points.shape != (LANDMARK_COUNT, 2):  # pragma: no cover - a different model file
                raise UsageError(f"the landmark model gives {points.shape[0]} points, not 68")
            total += points
        total /= len(self.box_scales)
        total += (x0, y0)
        return total

    def _patch_changed(self, crop: _GreyCrop, box: Box) -> bool:
        """Whether the face's patch stopped looking like last frame's (a cut, or the face left)."""
        if self._thumb is None:
            return False
        now = crop.thumbnail(box)
        return now is None or float(now @ self._thumb) < self.CUT_CORRELATION


class _GreyCrop:
    """The grey full-resolution pixels around a box: converted once, used for the cut check and
    the landmark prediction of the same frame."""

    __slots__ = ("gray", "x0", "y0")

    def __init__(self, image: np.ndarray, box: Box, margin: float) -> None:
        height, width = image.shape[:2]
        bw, bh = box[2] - box[0], box[3] - box[1]
        self.x0 = int(min(max(0, math.floor(box[0] - margin * bw)), max(width - 1, 0)))
        self.y0 = int(min(max(0, math.floor(box[1] - margin * bh)), max(height - 1, 0)))
        x1 = int(max(min(width, math.ceil(box[2] + margin * bw)), self.x0 + 1))
        y1 = int(max(min(height, math.ceil(box[3] + margin * bh)), self.y0 + 1))
        self.gray = cv2.cvtColor(image[self.y0:y1, self.x0:x1], cv2.COLOR_BGR2GRAY)

    def thumbnail(self, box: Box) -> np.ndarray | None:
        """The box as a 16x16 patch, zero mean and unit norm; None when off the picture or flat."""
        height, width = self.gray.shape
        x0, y0 = int(max(0, box[0] - self.x0)), int(max(0, box[1] - self.y0))
        x1, y1 = int(min(width, box[2] - self.x0)), int(min(height, box[3] - self.y0))
        if x1 - x0 < 4 or y1 - y0 < 4:
            return None
        step = max(1, min(x1 - x0, y1 - y0) // 32)  # subsample first: 16x16 needs few pixels
        patch = self.gray[y0:y1:step, x0:x1:step]
        patch = cv2.resize(patch, (16, 16), interpolation=cv2.INTER_AREA).astype(np.float32).ravel()
        patch -= patch.mean()
        norm = float(np.linalg.norm(patch))
        return None if norm < 16.0 else patch / norm
