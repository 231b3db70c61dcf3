"""A web page that plays the animation with the clip's sound, opened from disk with no network.

``html``: the animated SVG inline (no player library: the browser's SMIL plays
it) and the sound in an ``<audio>`` element, embedded as a data URI or, with
``audio_file``, read from the ``.m4a`` written beside the page. ``lottie-html``:
the Lottie document inline, played by lottie-web loaded from ``player_url``, a
URL the user gives (toonvec never fetches it).

The sound leads: a few lines of script make the drawing follow the audio
element's play, pause, seek and end, and correct it whenever it drifts by more
than a frame; a click on the drawing plays or pauses the sound. The page's
player (``show(t)``, ``time()``, ``play()``, ``pause()``) is ``window.toonvec``,
for a page's own controls. A page without sound just plays the animation, looping.
"""

from __future__ import annotations

import base64
import html
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import quote

from ..contracts import DEFAULT_TOLERANCE, Animation, ExportReport, ProgressCallback
from ..errors import ExportError
from .audio import EXTENSION, MIME, sound_of, write_sound
from .lottie import lottie_text
from .plan import KeyframeOptions, KeyframePlan, export_plan
from .svg import XML_DECLARATION
from .svg_anim import animated_svg_text

#: The id of the page's audio element and of the element that holds the drawing.
AUDIO_ID, PLAYER_ID = "toonvec-audio", "toonvec-player"
#: Where the drawing goes in the page's text (a control character no page text holds).
_INSIDE = "\x00svg\x00"

#: Keeps the drawing on the sound's time. ``player`` (show, play, pause) is defined before it.
_FOLLOW = """
const audio = document.getElementById("toonvec-audio");
const show = (t) => player.show(Math.min(Math.max(t, 0), LAST));
audio.addEventListener("play", () => { show(audio.currentTime); player.play(); });
audio.addEventListener("pause", () => { player.pause(); show(audio.currentTime); });
audio.addEventListener("seeked", () => show(audio.currentTime));
audio.addEventListener("timeupdate", () => {
  if (Math.abs(player.time() - audio.currentTime) > 1 / FPS) show(audio.currentTime);
});
audio.addEventListener("ended", () => { player.pause(); show(LAST); });
document.getElementById("toonvec-player").addEventListener("click", () => (audio.paused ? audio.play() : audio.pause()));
player.pause();
show(0);
window.toonvec = player;
"""

_SVG_PLAYER = """
const svg = document.querySelector("#toonvec-player svg");
const player = {
  show: (t) => svg.setCurrentTime(t), time: () => svg.getCurrentTime(),
  play: () => svg.unpauseAnimations(), pause: () => svg.pauseAnimations(),
};
"""

_LOTTIE_PLAYER = """
const anim = lottie.loadAnimation({container: document.getElementById("toonvec-player"), renderer: "svg",
  loop: SILENT, autoplay: SILENT, animationData: JSON.parse(document.getElementById("toonvec-lottie").textContent)});
let playing = false;
const player = {
  show: (t) => (playing ? anim.goToAndPlay(t * 1000, false) : anim.goToAndStop(t * 1000, false)),
  time: () => anim.currentFrame / FPS,
  play: () => { playing = true; anim.play(); }, pause: () => { playing = false; anim.pause(); },
};
"""


@dataclass(frozen=True, slots=True)
class PageOptions:
    """Options of the web pages."""

    #: Largest distance, in canvas pixels, between any control point shown and the exact drawing.
    tolerance: float = DEFAULT_TOLERANCE
    #: Play the clip's sound with the animation (a clip without sound gives a silent page).
    audio: bool = True
    #: The sound's file beside the page, by name (``toonvec export --audio`` writes it); "" embeds it.
    audio_file: str = ""


@dataclass(frozen=True, slots=True)
class LottiePageOptions(PageOptions):
    """Options of the lottie-html page: those of the SVG page, and where lottie-web is."""

    #: The URL of lottie-web's player script, which the page loads (toonvec never fetches it).
    player_url: str = ""


def _sound_source(animation: Animation, options: PageOptions, path: Path) -> str | None:
    """The ``src`` of the audio element: the file beside the page, or the sound as a data URI."""
    if not options.audio:
        return None
    if options.audio_file:
        return quote(options.audio_file.encode("utf-8", "surrogateescape"))
    sound = sound_of(animation)
    if sound is None:
        return None
    try:
        with tempfile.TemporaryDirectory(prefix="toonvec-sound.") as folder:
            file = Path(folder) / f"sound{EXTENSION}"
            write_sound(sound, file, output=path)
            data = file.read_bytes()
    except OSError as exc:
        raise ExportError(f"cannot encode the sound in a temporary folder: {exc.strerror or exc}", path=path) from None
    return f"data:{MIME};base64,{base64.b64encode(data).decode('ascii')}"


def _page(title: str, width: int, inside: str, after: str, script: str, src: str | None) -> str:
    """The page's text: the player element holding ``inside``, then ``after``, the audio element and the script."""
    audio = "" if src is None else (f'<audio id="{AUDIO_ID}" controls preload="auto" '
                                    f'src="{html.escape(src, quote=True)}"></audio>\n')
    code = "" if not script else f"<script>\n(() => {{{script}}})();\n</script>\n"
    text = ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{html.escape(title)}</title>\n"
            "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
            f"<style>body{{margin:0}} #{PLAYER_ID}{{width:{width}px;max-width:100%}} "
            f"#{PLAYER_ID} svg{{display:block;width:100%;height:auto}} audio{{display:block;width:{width}px;"
            "max-width:100%}</style>\n</head>\n<body>\n"
            f"<div id=\"{PLAYER_ID}\">{inside}</div>\n{after}{audio}{code}</body>\n</html>\n")
    return text


def _constants(animation: Animation, *, silent: bool) -> str:
    last = (animation.frame_count - 1) / animation.fps
    return f"\nconst FPS = {animation.fps!r}, LAST = {last!r}, SILENT = {'true' if silent else 'false'};"


def svg_page(plan: KeyframePlan, animation: Animation, src: str | None) -> Iterator[str]:
    """The page with the animated SVG inline and, when ``src`` is given, the sound beside it in sync;
    in pieces, the SVG's as it is made (a long clip's page is never held whole: 1.1 GB at 36,000 frames)."""
    script = "" if src is None else _constants(animation, silent=False) + _SVG_PLAYER + _FOLLOW
    head, _, tail = _page(f"toonvec: {animation.title}", animation.width, _INSIDE, "", script, src).partition(_INSIDE)
    svg = animated_svg_text(plan)
    yield head + next(svg).removeprefix(XML_DECLARATION)
    yield from svg
    yield tail


def lottie_page(plan: KeyframePlan, animation: Animation, src: str | None, player_url: str) -> Iterator[str]:
    """The page with the Lottie document inline (what ``export_lottie`` writes, shapes moved through
    their group transforms), played by lottie-web from ``player_url``; in pieces, the document's
    as it is made (1.6 GB at 36,000 frames when it was held whole)."""
    script = _constants(animation, silent=src is None) + _LOTTIE_PLAYER + ("" if src is None else _FOLLOW)
    head, _, tail = _page(f"toonvec: {animation.title}", animation.width, "", _INSIDE, script, src).partition(_INSIDE)
    yield head + '<script id="toonvec-lottie" type="application/json">'
    for piece in lottie_text(plan):
        yield piece.replace("<", "\\u003c")  # no "</script>" inside the script
    yield f'</script>\n<script src="{html.escape(player_url, quote=True)}"></script>\n' + tail


def export_html(animation: Animation, path: str | Path, options: PageOptions = PageOptions(),
                progress: ProgressCallback | None = None) -> ExportReport:
    """Write the page with the animated SVG inline (see the module's docstring)."""
    src = _sound_source(animation, options, Path(path))
    return export_plan(animation, path, KeyframeOptions(options.tolerance), progress, format="html",
                       encode=lambda plan: svg_page(plan, animation, src))


def export_lottie_html(animation: Animation, path: str | Path, options: LottiePageOptions = LottiePageOptions(),
                       progress: ProgressCallback | None = None) -> ExportReport:
    """Write the page that plays the Lottie document with lottie-web from ``options.player_url``."""
    if not options.player_url:
        raise ExportError("a lottie-html page needs the URL of lottie-web's player (--player-url)", path=path)
    src = _sound_source(animation, options, Path(path))
    return export_plan(animation, path, KeyframeOptions(options.tolerance), progress, format="lottie-html",
                       encode=lambda plan: lottie_page(plan, animation, src, options.player_url), motion=True,
                       easing=True)
