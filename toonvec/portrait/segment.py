"""Background, hair and skin in an upright crop of the photo (the seed's first step of 2.2).

The seed separates the regions by hierarchical bi-level thresholding; toonvec uses today's
tools for the same three regions, seeded by the landmarks:

* the **person** (head, hair, body) against the background: OpenCV's GrabCut, started from
  the face polygon as sure foreground, an ellipse over the head as probable foreground and
  the crop's top and upper sides as sure background;
* **skin**: a Gaussian colour model (Lab) of the two cheeks; a person pixel within
  :data:`SKIN_SIGMAS` of it is skin;
* **hair**: person pixels that are not skin, outside the face polygon, connected to the
  band over the forehead or the temples, and above ``chin + HAIR_BELOW_CHIN`` (long hair
  reaches past the jaw; the clothes below do not count).

Everything is computed in the *work frame*: the photo rotated so the eyes are level and
scaled so they are :data:`WORK_EYES` pixels apart, which keeps GrabCut fast on any photo.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ..contracts import Point

#: Eye distance in the work frame, pixels.
WORK_EYES = 48.0
#: The crop around the eyes' midpoint, in eye distances: half width, above, below.
HALF_WIDTH, ABOVE, BELOW = 2.8, 2.6, 3.6
#: Mahalanobis distance (in the cheeks' own spread) within which a colour is skin.
SKIN_SIGMAS = 3.0
#: How far above the brows the probable head reaches (eye distances): a skull's top is about
#: 1.5 above them; a dark-haired head against a dark background needs the hint.
HEAD_TOP = 1.5
#: The sure skull over the brows: half its width (in half face widths) and its height (eye distances).
SKULL = (0.92, 1.15)
#: The body's probable region: from this far under the chin (eye distances), widening to this many
#: half face widths at the crop's bottom.
TORSO_TOP, TORSO_WIDTH = 0.6, 2.0
#: How far below the chin hair may reach, in eye distances.
HAIR_BELOW_CHIN = 2.2

FACE_OUTLINE = ("10.10", "2.14", "2.1", "2.13", "10.9", "4.5", "4.3", "4.1", "4.2", "4.4", "4.6")


@dataclass(frozen=True, slots=True)
class Regions:
    """The work frame: its image, the similarity from photo to it, and the masks (uint8 0/1)."""

    image: np.ndarray
    matrix: np.ndarray  # 2x3, photo -> work
    valid: np.ndarray
    person: np.ndarray
    skin: np.ndarray
    hair: np.ndarray
    face: np.ndarray
    points: dict[str, Point]

    @property
    def unit(self) -> float:
        return WORK_EYES


def eye_centres(points: dict[str, Point]) -> tuple[np.ndarray, np.ndarray]:
    """The centres of the subject's right and left eye: the means of each eye's corners."""
    return (np.mean([points["3.8"], points["3.12"]], axis=0), np.mean([points["3.7"], points["3.11"]], axis=0))


def work_matrix(points: dict[str, Point], roll: float) -> tuple[np.ndarray, tuple[int, int]]:
    """The similarity photo -> work frame (eyes level, :data:`WORK_EYES` apart) and the frame's size."""
    right, left = eye_centres(points)
    centre = (right + left) / 2.0
    scale = WORK_EYES / max(float(np.hypot(*(left - right))), 1e-6)
    m = cv2.getRotationMatrix2D((float(centre[0]), float(centre[1])), roll, scale)
    width, height = round(2 * HALF_WIDTH * WORK_EYES), round((ABOVE + BELOW) * WORK_EYES)
    m[:, 2] += (width / 2.0 - centre[0], ABOVE * WORK_EYES - centre[1])
    return m, (width, height)


def to_work(matrix: np.ndarray, points: dict[str, Point]) -> dict[str, Point]:
    return {k: (float(matrix[0, 0] * x + matrix[0, 1] * y + matrix[0, 2]),
                float(matrix[1, 0] * x + matrix[1, 1] * y + matrix[1, 2])) for k, (x, y) in points.items()}


def segment(image: np.ndarray, points: dict[str, Point], roll: float) -> Regions:
    """Warp the photo into the work frame and split it into person, skin and hair."""
    matrix, (width, height) = work_matrix(points, roll)
    flags = cv2.INTER_AREA if abs(np.linalg.det(matrix[:, :2])) < 1.0 else cv2.INTER_LINEAR
    work = cv2.warpAffine(image, matrix, (width, height), flags=flags, borderMode=cv2.BORDER_REPLICATE)
    valid = cv2.warpAffine(np.ones(image.shape[:2], np.uint8), matrix, (width, height), flags=cv2.INTER_NEAREST)
    pts = to_work(matrix, points)
    face = np.zeros((height, width), np.uint8)
    cv2.fillPoly(face, [np.round([pts[n] for n in FACE_OUTLINE]).astype(np.int32)], 1)
    person = _person(work, valid, face, pts)
    skin = _skin(work, person, pts) & person
    hair = _hair(person, skin, face, pts)
    return Regions(work, matrix, valid, person, skin, hair, face, pts)


def _person(work: np.ndarray, valid: np.ndarray, face: np.ndarray, pts: dict[str, Point]) -> np.ndarray:
    height, width = work.shape[:2]
    u = WORK_EYES
    mask = np.full((height, width), cv2.GC_PR_BGD, np.uint8)
    mid_x = (pts["10.10"][0] + pts["10.9"][0]) / 2.0
    half = (pts["10.9"][0] - pts["10.10"][0]) / 2.0
    brow_y = min(pts["4.4"][1], pts["4.3"][1])
    head = (round(mid_x), round(brow_y)), (round(1.25 * half), round(HEAD_TOP * u))
    cv2.ellipse(mask, head[0], head[1], 0, 0, 360, cv2.GC_PR_FGD, -1)
    chin_y = pts["2.1"][1]
    neck = np.round([(mid_x - 0.5 * half, chin_y - 0.2 * u), (mid_x + 0.5 * half, chin_y + 0.5 * u)]).astype(int)
    cv2.rectangle(mask, tuple(neck[0]), tuple(neck[1]), cv2.GC_PR_FGD, -1)
    # The body below the neck is the person too: left to the background's colour model, a dark
    # suit taught it dark hair, and the hair went with the suit.
    shoulders = chin_y + TORSO_TOP * u
    torso = np.round([(mid_x - 0.7 * half, shoulders), (mid_x + 0.7 * half, shoulders),
                      (mid_x + TORSO_WIDTH * half, height), (mid_x - TORSO_WIDTH * half, height)]).astype(np.int32)
    cv2.fillPoly(mask, [torso], cv2.GC_PR_FGD)
    edge = max(2, round(0.06 * u))
    border = np.zeros((height, width), bool)
    border[:edge, :] = True
    side_rows = slice(0, max(edge, round(chin_y - 0.3 * u)))
    border[side_rows, :edge] = True
    border[side_rows, -edge:] = True
    mask[border] = cv2.GC_BGD
    inner = cv2.erode(face, np.ones((3, 3), np.uint8), iterations=max(1, round(0.05 * u)))
    mask[inner > 0] = cv2.GC_FGD
    # The skull is always the person, under hair or bare: a cap over the brows no narrower than
    # the temples and no taller than the least of skulls is sure foreground, so the hair's colours
    # are in the person's model from the start (dark hair on a dark backdrop was lost with it).
    skull = np.zeros_like(mask)
    cv2.ellipse(skull, (round(mid_x), round(brow_y)), (round(SKULL[0] * half), round(SKULL[1] * u)), 0, 180, 360, 1, -1)
    mask[(skull > 0) & (valid > 0)] = cv2.GC_FGD
    work = _outside_filled(work, valid, border)
    mask[valid == 0] = cv2.GC_BGD
    bgd, fgd = np.zeros((1, 65), np.float64), np.zeros((1, 65), np.float64)
    cv2.setRNGSeed(0)  # GrabCut's colour models start from k-means: the same photo, the same regions
    cv2.grabCut(work, mask, None, bgd, fgd, 5, cv2.GC_INIT_WITH_MASK)
    person = ((mask == cv2.GC_FGD) | (mask == cv2.GC_PR_FGD)).astype(np.uint8)
    person &= valid | (np.arange(height)[:, None] > chin_y).astype(np.uint8)  # outside the photo: not hair
    count, labels, _stats, _ = cv2.connectedComponentsWithStats(person, connectivity=4)
    if count > 1:
        keep = labels[round(pts["9.3"][1]), round(pts["9.3"][0])]
        person = (labels == keep).astype(np.uint8) if keep else person
    return person


def _outside_filled(work: np.ndarray, valid: np.ndarray, border: np.ndarray) -> np.ndarray:
    """The frame with what lies outside the photo in one colour, the median of the photo's own
    border background (the caller makes it sure background): the warp's replicated edge repeats
    whatever the photo's edge shows, and where a head leaves the photo that is hair, which as
    "background" taught GrabCut to cut the hair away."""
    if valid.all():
        return work
    seen = border & (valid > 0)
    sample = work[seen] if seen.sum() >= 8 else work[valid > 0]
    out = work.copy()
    out[valid == 0] = np.median(sample, axis=0).astype(work.dtype) if len(sample) else 0
    return out


def cheek_patches(pts: dict[str, Point]) -> list[tuple[float, float, float]]:
    """Centres and radius (work pixels) of the two cheek patches: under each eye's centre,
    halfway down to the nose bottom, clear of the nose, the lids' shadow and the smile's fold."""
    r = 0.16 * WORK_EYES
    out = []
    for outer, inner in (("3.8", "3.12"), ("3.7", "3.11")):
        cx = 0.6 * pts[outer][0] + 0.4 * pts[inner][0]
        cy = 0.45 * pts[outer][1] + 0.55 * pts["9.15"][1]
        out.append((cx, cy, r))
    return out


def patch_pixels(image: np.ndarray, patches: list[tuple[float, float, float]]) -> np.ndarray:
    """The pixels (n, 3) inside the round patches."""
    mask = np.zeros(image.shape[:2], np.uint8)
    for cx, cy, r in patches:
        cv2.circle(mask, (round(cx), round(cy)), max(1, round(r)), 1, -1)
    return image[mask > 0]


def _gaussian(sample: np.ndarray, floor: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Mean, inverse covariance and log-determinant of a colour sample (with a floor on the spread)."""
    cov = np.cov(sample.T) + floor
    return sample.mean(axis=0), np.linalg.inv(cov), float(np.linalg.slogdet(cov)[1])


def _distance(lab: np.ndarray, model: tuple[np.ndarray, np.ndarray, float]) -> np.ndarray:
    mean, inv, _ = model
    diff = lab.reshape(-1, 3) - mean
    return np.sqrt(np.einsum("ij,jk,ik->i", diff, inv, diff)).reshape(lab.shape[:2])


def _skin(work: np.ndarray, person: np.ndarray, pts: dict[str, Point]) -> np.ndarray:
    """Skin: near the cheeks' colour, and nearer to it than to the crown's (hair) colour when the
    crown has one: two colour classes, the way the seed's bi-level thresholds split two regions."""
    lab = cv2.cvtColor(work, cv2.COLOR_BGR2LAB).astype(np.float64)
    sample = patch_pixels(lab, cheek_patches(pts))
    # The cheeks' middle lightness only: a smile's highlight and fold would widen the model into the hair.
    lo, hi = np.percentile(sample[:, 0], [15, 90])
    sample = sample[(sample[:, 0] >= lo) & (sample[:, 0] <= hi)]
    # A floor on the spread: a flat-lit face (or a greyscale photo) must not make skin a single colour.
    skin_model = _gaussian(sample, np.diag([144.0, 9.0, 9.0]))  # lightness: forehead and cheeks are lit apart
    d_skin = _distance(lab, skin_model)
    skin = d_skin < SKIN_SIGMAS
    u = WORK_EYES
    brow_y = min(pts["4.4"][1], pts["4.3"][1])
    crown = np.zeros(skin.shape, bool)
    crown[max(0, round(brow_y - 2.0 * u)):max(0, round(brow_y - 0.8 * u)),
          max(0, round(pts["10.10"][0])):max(0, round(pts["10.9"][0]))] = True
    # Unlike skin and darker than it: a lit forehead (brighter) must not teach "hair". Blond or white
    # hair lighter than the skin gets no second class, and the cheeks' model alone decides.
    spread_l = float(np.sqrt(np.cov(sample.T)[0, 0] + 144.0))
    crown &= (person > 0) & (d_skin > 2.0) & (lab[..., 0] < skin_model[0][0] - spread_l)
    if crown.sum() > 0.1 * u * u:
        hair_model = _gaussian(lab[crown], np.diag([16.0, 4.0, 4.0]))
        d_hair = _distance(lab, hair_model)
        skin &= d_skin ** 2 + skin_model[2] < d_hair ** 2 + hair_model[2]
    return cv2.morphologyEx(skin.astype(np.uint8), cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))


def _hair(person: np.ndarray, skin: np.ndarray, face: np.ndarray, pts: dict[str, Point]) -> np.ndarray:
    height, _width = person.shape
    u = WORK_EYES
    limit = min(height, round(pts["2.1"][1] + HAIR_BELOW_CHIN * u))
    grown_face = cv2.dilate(face, np.ones((3, 3), np.uint8), iterations=max(1, round(0.04 * u)))
    hair = person & (1 - skin) & (1 - grown_face)
    hair[limit:, :] = 0
    hair = cv2.morphologyEx(hair, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    count, labels = cv2.connectedComponents(hair, connectivity=8)
    if count <= 1:
        return hair
    seeds = np.zeros_like(hair)
    brow_y = min(pts["4.4"][1], pts["4.3"][1])
    left, right = round(pts["10.10"][0] - 0.3 * u), round(pts["10.9"][0] + 0.3 * u)
    seeds[max(0, round(brow_y - 1.6 * u)):max(1, round(brow_y)), max(0, left):max(1, right)] = 1
    keep = np.unique(labels[(seeds > 0) & (hair > 0)])
    keep = keep[keep > 0]
    return np.isin(labels, keep).astype(np.uint8)
