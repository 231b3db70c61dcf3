"""Which of a rig's viseme layers shows for a voice's cue: Rhubarb's letters and Character Animator's names.

Rhubarb Lip Sync documents its shapes by the sounds they show; Character Animator names its
layers by sounds too, so one table ties them: a letter's layers in order of preference, the
closest first. A rig drawn with Rhubarb's own letters shows the letter's layer. ``D`` and ``F``
are names in both sets (Character Animator's d/t and f/v, Rhubarb's wide open and puckered
mouths), so a rig is read as Character Animator's when it has any name only that set uses.
"""

from __future__ import annotations

from collections.abc import Collection

PREFIX = "viseme:"
#: Rhubarb's letter -> Character Animator's layers (normalised names), the closest first.
ANIMATOR = {
    "A": ("m",),                       # m, b, p: lips shut
    "B": ("s", "d", "ee"),             # most consonants: slightly open, teeth together
    "C": ("ee", "uh", "ah", "aa"),     # e as in men, a as in bat: open
    "D": ("ah", "aa", "surprised"),    # a as in father: wide open
    "E": ("oh", "uh"),                 # o: rounded, slightly open
    "F": ("w-oo", "woo", "oh"),        # w, oo: puckered
    "G": ("f",),                       # f, v: upper teeth on the lower lip
    "H": ("l",),                       # l: tongue raised behind the teeth
    "X": ("neutral",),                 # rest
}
RHUBARB = tuple(ANIMATOR)
#: Names only Character Animator uses (``d`` and ``f`` are in both sets).
ANIMATOR_ONLY = (frozenset(n for names in ANIMATOR.values() for n in names) | {"r", "smile"}) - {"d", "f"}
#: Rhubarb's extended shapes, drawn as a basic one when a rig leaves them out (as Rhubarb documents).
EXTENDED = {"G": "B", "H": "C", "X": "A"}


def letter_of(name: str) -> str | None:
    """The Rhubarb letter a Character Animator layer (normalised name) shows: the one it is the
    first choice of, else the first it stands in for, if any."""
    for rank in (0, None):
        for letter, names in ANIMATOR.items():
            if name in (names[:1] if rank == 0 else names):
                return letter
    return None


def cued_layer(letter: str, roles: Collection[str], rest: str) -> str | None:
    """The role (``viseme:<name>``) of the layer to show for ``letter`` among a rig's ``roles``
    (``rest``: the one drawn at rest), or None when the rig has no layer for it."""
    names = {r[len(PREFIX):] for r in roles if r.startswith(PREFIX)}
    if not names or letter not in ANIMATOR:
        return None
    animator = bool(names & ANIMATOR_ONLY)
    wanted = ANIMATOR[letter] if animator else (letter.lower(), EXTENDED.get(letter, letter).lower())
    found = next((PREFIX + n for n in wanted if n in names), None)
    if found is None and letter == "X":
        return rest or None
    return found
