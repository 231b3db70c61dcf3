"""The photo model's palette as a person sees it (#25): the photo's cast taken out on the face's
own neutrals (eye whites, teeth, grey world), skin from its lit midtones, hair kinds kept.

Photos, none committed: the shared ``portrait-obama.jpg`` (White House; public domain: teeth
shown, so sclera and teeth both balance it) and scikit-image's ``astronaut`` (NASA; public domain).
"""

from __future__ import annotations

import os
from pathlib import Path

import cv2
import numpy as np
import pytest
from conftest import SHARED_DATA

from toonvec.model import load_model
from toonvec.portrait.balance import to_linear, white_balance
from toonvec.portrait.colours import (
    colour_lab,
    hair_kind,
    hex_colour,
    in_skin_locus,
    sample_palette,
)
from toonvec.portrait.outline import head_outline
from toonvec.portrait.photo import find_face
from toonvec.portrait.segment import eye_centres, segment

#: The cast a warm lamp or a camera's wrong white balance leaves: red up, blue down (BGR order).
CAST = (0.8, 1.0, 1.25)


def _photo(name: str, tmp_path: Path) -> Path:
    if name == "obama":
        path = SHARED_DATA / "portrait-obama.jpg"
        if not path.is_file():
            if os.environ.get("CI"):
                pytest.fail(f"{path} is missing: CI must have ../shared/data")
            pytest.skip("the shared Obama portrait is not here")
        return path
    try:
        from skimage import data
    except ImportError:
        if os.environ.get("CI"):
            pytest.fail("scikit-image is missing: the test extra installs it")
        pytest.skip("scikit-image is not installed (pip install -e '.[test]')")
    path = tmp_path / "astronaut.png"
    cv2.imwrite(str(path), cv2.cvtColor(data.astronaut(), cv2.COLOR_RGB2BGR))
    return path


def _palette(path: Path) -> tuple[dict[str, str], object]:
    """The palette as the photo model samples it (regions and hairline as assemble makes them)."""
    sitting = find_face(path)
    regions = segment(sitting.image, sitting.points, sitting.roll)
    base = load_model("male")
    right, left = eye_centres(dict(base.points))
    outline = head_outline(regions, base.points, float(np.hypot(*(left - right))))
    return sample_palette(regions, outline.hairline, bald=outline.bald, photo=sitting.image), white_balance(regions, sitting.image)


def _distance(a: str, b: str) -> float:
    return float(np.linalg.norm(colour_lab(a) - colour_lab(b)))


def test_a_colour_cast_is_taken_out(tmp_path):
    """The portrait with its channels multiplied by (1.25, 1.0, 0.8) gives nearly the palette of
    the photo itself: the cast moves the cheeks' pixels by ~20 Delta E, the balanced palette
    by under 6 (the skin 6.4, which the camera's clipping of the red channel on the lit cheeks costs)."""
    path = _photo("obama", tmp_path)
    image = cv2.imread(str(path))
    cast = tmp_path / "cast.png"
    cv2.imwrite(str(cast), np.clip(image * np.array(CAST), 0, 255).astype(np.uint8))
    plain, plain_balance = _palette(path)
    tinted, tinted_balance = _palette(cast)
    assert "sclera" in tinted_balance.source and "teeth" in tinted_balance.source
    # The cast is real: the skin's colour cast as the photo was moves by more than twice the bound.
    skin = np.array([int(plain["skin"][i:i + 2], 16) for i in (5, 3, 1)], float)
    moved = _distance(plain["skin"], hex_colour(skin * CAST))  # BGR, clipped as the camera clips
    assert moved > 12, moved
    # The balance found it: blue gained and red lost against the plain photo's gains, as the cast's inverse.
    ratio = np.array(tinted_balance.gains) / np.array(plain_balance.gains)
    expected = 1.0 / to_linear(np.array(CAST) * 200.0) * to_linear(np.full(3, 200.0))
    assert np.all(np.abs(np.log(ratio / ratio[1]) - np.log(expected / expected[1])) < 0.25), (ratio, expected)
    for key in ("hair", "brow", "lips", "iris", "clothes"):
        assert _distance(plain[key], tinted[key]) < 6, (key, plain[key], tinted[key])
    assert _distance(plain["skin"], tinted["skin"]) < 7, (plain["skin"], tinted["skin"])


def test_skin_hair_and_eyes_keep_their_kind(tmp_path):
    """Obama's greying black hair is not blond or red, the astronaut's dark-blond hair is neither
    black nor grey; brown eyes stay brown (warm, dark); skin lies in the skin locus."""
    obama, _ = _palette(_photo("obama", tmp_path))
    astronaut, _ = _palette(_photo("astronaut", tmp_path))
    assert hair_kind(obama["hair"]) in ("black", "grey", "brown"), obama["hair"]
    assert hair_kind(astronaut["hair"]) in ("blond", "brown"), astronaut["hair"]
    for palette in (obama, astronaut):
        lightness, a, b = colour_lab(palette["iris"])
        assert lightness < 45 and b > 0, palette["iris"]  # brown eyes: dark and warm
        lightness, a, b = colour_lab(palette["skin"])
        hue = np.degrees(np.arctan2(b, a))
        assert 27 <= hue <= 69 and np.hypot(a, b) > 14.5, palette["skin"]  # the locus, give or take 8-bit rounding
    assert colour_lab(obama["skin"])[0] < colour_lab(astronaut["skin"])[0] - 8  # his skin is darker than hers


@pytest.mark.parametrize(("colour", "kind"), [
    ("#1c1612", "black"), ("#5a3e2b", "brown"), ("#d6bf86", "blond"), ("#b5562c", "red"),
    ("#8d8b88", "grey"), ("#d9d8d4", "white"), ("#a9a5a0", "grey"),
])
def test_hair_kinds(colour, kind):
    assert hair_kind(colour) == kind


def test_skin_outside_the_locus_is_met_at_its_edge():
    """A lavender or grey-green skin (a graded photo the balance could not undo) is brought to the
    locus' edge with its lightness kept; a skin inside the locus is left exactly as it is."""
    for bgr in ((200, 170, 205), (150, 185, 170)):
        fixed = in_skin_locus(np.array(bgr, float))
        lightness, a, b = colour_lab(hex_colour(fixed))
        assert 27 <= np.degrees(np.arctan2(b, a)) <= 69 and np.hypot(a, b) >= 14.5
        assert abs(lightness - colour_lab(hex_colour(np.array(bgr, float)))[0]) < 1.5
    inside = np.array([120.0, 150.0, 200.0])
    assert np.array_equal(in_skin_locus(inside), inside)
