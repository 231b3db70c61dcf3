"""Which paint gets which slot, and what the themes make of the slots (toonvec/formats/themes.py)."""

from __future__ import annotations

import pytest

from toonvec.formats.themes import (
    Slot,
    for_dark_background,
    grey,
    luminance,
    plan_slots,
    role,
    themes,
)


def test_the_roles_a_person_looks_for():
    assert role("face", "face-contour", "fill") == "skin" and role("face", "face-contour", "stroke") == "outline"
    assert role("left-ear", "left-ear-outline", "stroke") == "outline"
    assert role("body", "neck", "fill") == "neck" and role("body", "neck", "stroke") == "outline"
    assert role("body", "clothes", "fill") == "clothes" and role("body", "clothes", "stroke") == "clothes-line"
    assert role("fringe", "fringe", "fill") == "hair"
    assert role("right-eyebrow", "right-eyebrow-outline", "stroke") == "brows"
    assert role("left-eye", "left-eye-iris", "fill") == "iris"
    assert role("left-eye", "left-eye-lid", "fill") == "eye-line"
    assert role("left-eye", "left-eye-white", "fill") == "eye-white"
    assert role("left-eye", "Left_Eyeball", "fill") == "eye-white"  # a rig's own name
    assert role("mouth", "upper-lip", "fill") == "lips" and role("mouth", "teeth", "fill") == "teeth"
    assert role("glasses", "glasses-right-lens", "stroke") == "glasses-line"


def test_one_default_colour_per_slot():
    plan = plan_slots([
        ("hair", "hair-outline", "#3a2a1e", "#1e140c"),
        ("hair", "hair-sheen", "#5a4330", None),  # another colour of the same role: its own slot
        ("hair", "hair-parting", "#1E140C", None),  # the hair's line colour: shares that slot
        ("face", "face-contour", "#f2c9a0", "#7a4a2a"),
        ("left-eyebrow", "left-eyebrow-outline", "#3a2a1e", "#3a2a1e"),  # the hair's colour, another region
        ("face", "face-mark", None, None),  # a gradient paint (given as None) keeps its colour
    ])
    assert [(s.id, s.colour) for s in plan.slots] == [
        ("hair", "#3a2a1e"), ("hair-line", "#1e140c"), ("hair-2", "#5a4330"), ("skin", "#f2c9a0"),
        ("outline", "#7a4a2a"), ("brows", "#3a2a1e")]
    assert plan.paints[("hair-parting", "fill")] == "hair-line"
    assert plan.paints[("left-eyebrow-outline", "stroke")] == plan.paints[("left-eyebrow-outline", "fill")] == "brows"
    assert ("face-mark", "fill") not in plan.paints


@pytest.mark.parametrize("colour", ["#f2c9a0", "#34506e", "#000000", "#ffffff", "#c8796a"])
def test_greyscale_keeps_the_luminance(colour):
    shade = grey(colour)
    assert shade[1:3] == shade[3:5] == shade[5:7]
    assert luminance(shade) == pytest.approx(luminance(colour), abs=0.004)


def test_the_dark_background_theme():
    assert luminance(for_dark_background(Slot("outline", "outline", "#7a4a2a"))) > 0.6  # a light line
    assert luminance(for_dark_background(Slot("hair", "hair", "#1e140c"))) > luminance("#1e140c") * 3
    assert for_dark_background(Slot("skin", "skin", "#f2c9a0")) == "#f2c9a0"
    assert for_dark_background(Slot("nose", "nose", "#8a5a3a")) == "#8a5a3a"  # drawn over the skin: kept
    slots = [Slot("skin", "skin", "#f2c9a0"), Slot("outline", "outline", "#7a4a2a")]
    made = themes(slots)
    assert list(made) == ["model", "greyscale", "dark-background"]
    assert made["model"] == {"skin": "#f2c9a0", "outline": "#7a4a2a"}
    assert all(set(theme) == {"skin", "outline"} for theme in made.values())


def test_the_photo_models_new_parts_take_the_slots_a_person_would_expect():
    """A V neck's skin is the neck's slot (recolouring the neck leaves no V behind); a dark hat is
    lifted on a dark page like dark hair, and its outline made light like the hair's."""
    plan = plan_slots([("body", "neck", "#c08a6a", "#6a4030"), ("neckline", "neckline-v", "#c08a6a", None),
                       ("hat", "hat-crown", "#141a2a", "#0a0d15")])
    assert plan.paints[("neckline-v", "fill")] == plan.paints[("neck", "fill")] == "neck"
    slots = {s.id: s for s in plan.slots}
    dark = themes(plan.slots)["dark-background"]
    assert luminance(dark["hat"]) > luminance(slots["hat"].colour)
    assert luminance(dark["hat-line"]) > 0.5
