"""An SVG rig's viseme layers chosen by the voice's cues (#27): real pocketsphinx aligning a sentence
that espeak-ng speaks here, the rig's own layers swapped in the drawing and in the Lottie.

Two rigs: one with Character Animator's fourteen mouth layers and one with Rhubarb's letters. At
every frame the layer named for the cue showing then is the only mouth drawn (the others at
opacity 0), and the Lottie holds the same opacities. Without a cue (a tracked clip) the mouth's
shape still chooses, and ``--mouth both`` cues only what the voice sets.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
from speech import espeak, letters_at

pytest.importorskip("pocketsphinx")
if espeak() is None:  # scripts/test.sh installs it
    pytest.skip("needs Debian's espeak-ng (apt-get install espeak-ng)", allow_module_level=True)

import toonvec
from toonvec.contracts import Pose
from toonvec.draw.face import draw_face
from toonvec.pipeline import animation_from_track, animation_from_voice
from toonvec.rig.visemes import letter_of
from toonvec.voice.listen import listen

RIGS = Path(__file__).resolve().parent.parent / "samples" / "rigs"
SENTENCE = "My father loves blue moon pie, and five cheap sweets."
ANIMATOR = ("Neutral", "Ah", "D", "Ee", "F", "L", "M", "Oh", "R", "S", "Uh", "W-Oo", "Smile", "Surprised")
#: The layer each cue shows, written out from Rhubarb's documentation (not read from the code).
ANIMATOR_FOR = {"A": "M", "B": "S", "C": "Ee", "D": "Ah", "E": "Oh", "F": "W-Oo", "G": "F", "H": "L", "X": "Neutral"}
RHUBARB = tuple("ABCDEFGHX")


def _rig(folder: Path, names: tuple[str, ...]) -> Path:
    """The sample Character Animator face with its Mouth group redrawn as one layer per name."""
    layers = []
    for k, name in enumerate(names):
        rx, ry = 18 + 2 * (k % 7), 2 + 3 * (k % 5)
        layers.append(f'      <g id="{name}"><ellipse cx="256" cy="376" rx="{rx}" ry="{ry}" fill="#4a1010" '
                      f'stroke="#7a2e26" stroke-width="2"/></g>')
    art = (RIGS / "animator-face.svg").read_text()
    mouth = '    <g id="Mouth">\n' + "\n".join(layers) + "\n    </g>\n"
    art, count = re.subn(r'    <g id="Mouth">.*?\n    </g>\n', mouth, art, flags=re.S)
    assert count == 1
    path = folder / f"rig-{len(names)}.svg"
    path.write_text(art)
    return path


@pytest.fixture(scope="module")
def sentence(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sentence")
    sound, text = folder / "sentence.wav", folder / "sentence.txt"
    subprocess.run([espeak(), "-s", "140", "-w", str(sound), SENTENCE], check=True, capture_output=True)
    text.write_text(SENTENCE + "\n")
    heard = listen(sound, text=text)
    assert heard.method == "aligned"
    return folder, sound, text, heard


def _shown(drawing, role_of) -> dict[str, float]:
    """Each viseme layer's opacity (all its shapes alike)."""
    out: dict[str, set[float]] = {}
    for s in drawing.shapes:
        if role_of.get(s.name, "").startswith("viseme:"):
            out.setdefault(role_of[s.name], set()).add(s.opacity)
    assert all(len(v) == 1 for v in out.values()), out
    return {role: v.pop() for role, v in out.items()}


def _lottie_opacity(doc: dict, name: str, frame: int) -> float:
    """The opacity (percent) of the shape group named ``name`` at ``frame``."""
    def groups(items):
        for item in items:
            if item.get("ty") == "gr":
                yield item
                yield from groups(item.get("it", []))

    found = [g for layer in doc["layers"] for g in groups(layer.get("shapes", [])) if g.get("nm") == name]
    assert len(found) == 1, name
    o = next(i for i in found[0]["it"] if i.get("ty") == "tr")["o"]
    if not o["a"]:
        return o["k"]
    keys = [k for k in o["k"] if k["t"] <= frame]
    return keys[-1]["s"][0]


@pytest.mark.parametrize("names,layer_for", [(ANIMATOR, ANIMATOR_FOR), (RHUBARB, {c: c for c in RHUBARB})],
                         ids=["character-animator", "rhubarb"])
def test_each_cue_shows_its_layer_in_the_drawing_and_the_lottie(sentence, tmp_path, names, layer_for):
    folder, sound, text, heard = sentence
    rig = _rig(tmp_path, names)
    model = toonvec.load_model(rig)
    role_of = {s.shape.name: s.role for s in model.artwork.shapes}
    assert {r for r in role_of.values() if r.startswith("viseme:")} == {f"viseme:{n.lower()}" for n in names}
    animation = animation_from_voice(heard, model)
    drawings = list(animation.frames())
    cued = letters_at(heard.cues, [k / animation.fps + 1e-6 for k in range(len(drawings))])
    assert set(cued) >= set("ABDEFGX"), set(cued)  # the sentence shuts, opens, rounds and bites
    for k, (drawing, letter) in enumerate(zip(drawings, cued)):
        want = f"viseme:{layer_for[letter].lower()}"
        shown = _shown(drawing, role_of)
        assert shown.pop(want) == 1.0 and set(shown.values()) == {0.0}, (k, letter, want)
    out = tmp_path / "talk.json"
    result = subprocess.run([sys.executable, "-m", "toonvec", "export", str(sound), "--text", str(text), "--model",
                             str(rig), "-o", str(out), "-q"], capture_output=True, text=True, timeout=600, check=False)
    assert result.returncode == 0, result.stderr
    doc = json.loads(out.read_text())
    assert doc["op"] == len(drawings)
    visemes = [name for name, role in role_of.items() if role.startswith("viseme:")]
    for k, drawing in enumerate(drawings):
        want = {s.name: s.opacity * 100 for s in drawing.shapes if s.name in visemes}
        assert {n: _lottie_opacity(doc, n, k) for n in visemes} == want, k


def test_without_a_cue_the_mouths_shape_chooses_and_a_cue_overrides_it() -> None:
    model = toonvec.load_model(RIGS / "animator-face.svg")
    role_of = {s.shape.name: s.role for s in model.artwork.shapes}
    points = dict(model.points)
    width = points["8.3"][0] - points["8.4"][0]
    points["2.3"] = (points["2.3"][0], points["2.2"][1] + 0.5 * width)  # wide open
    assert _visible(draw_face(model, Pose(points)), role_of) == "viseme:ah"
    assert _visible(draw_face(model, Pose(points, viseme="A")), role_of) == "viseme:m"
    assert _visible(draw_face(model, Pose(model.points, viseme="E")), role_of) == "viseme:oh"
    # A letter the rig has no layer for (the sample has no L): the shape chooses again.
    assert _visible(draw_face(model, Pose(model.points, viseme="H")), role_of) == "viseme:neutral"


def test_both_cues_the_voices_closures_rounding_and_teeth_on_the_tracked_mouth(obama_track) -> None:
    from toonvec.tracker.measures import mouth_ratio

    model = toonvec.load_model(RIGS / "animator-face.svg")
    role_of = {s.shape.name: s.role for s in model.artwork.shapes}
    heard = listen(obama_track.clip.path)
    video = [_visible(d, role_of) for d in animation_from_track(obama_track, model).frames()]
    both = [_visible(d, role_of) for d in animation_from_track(obama_track, model, voice=heard).frames()]
    start = obama_track.frames[0].time
    times = [f.time - start + 1e-6 for f in obama_track.frames]
    cued = letters_at(heard.cues, times)
    # The voice's closure (A) keeps its length, but lands where the tracked lips come closest,
    # within 0.12 s of where the recogniser put it (obama2s: three frames early of it).
    closure = next(c for c in heard.cues if c.value == "A")
    voiced = [k for k, letter in enumerate(cued) if letter == "A"]
    near = [k for k, t in enumerate(times) if closure.start - 0.12 <= t < closure.end + 0.12]
    tracked = [mouth_ratio(o.points) if o.found else 1.0 for o in obama_track.frames]
    n = len(voiced)
    first = min(near[: len(near) - n + 1], key=lambda j: sum(tracked[j : j + n]))
    shut = set(range(first, first + n))
    assert shut != set(voiced) and max(tracked[k] for k in shut) < min(tracked[k] for k in voiced), (shut, voiced)
    rounded = {"E": "viseme:oh", "F": "viseme:oh"}  # the sample has no W-Oo layer
    for k, letter in enumerate(cued):
        if k in shut:
            assert both[k] == "viseme:m", k
        elif letter in rounded:
            assert both[k] == rounded[letter], (k, letter)
        elif letter != "G":  # the video's frame (and one the closure left): its shape chooses, as without the voice
            assert both[k] == video[k], (k, letter)


def _visible(drawing, role_of) -> str:
    roles = {role_of[s.name] for s in drawing.shapes if s.part == "mouth" and s.opacity > 0}
    assert len(roles) == 1, roles
    return roles.pop()


def test_the_letter_table_reads_both_ways() -> None:
    for letter, name in ANIMATOR_FOR.items():
        assert letter_of(name.lower()) == letter
    assert letter_of("r") is None and letter_of("smile") is None
