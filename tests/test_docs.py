"""The manual: the MkDocs site builds with --strict, and every command it shows is one the real parser takes.

Every ``toonvec ...`` line in a code block of docs/ and the README must parse with
``toonvec.cli.build_parser`` (an unknown flag or a bad choice fails; files need not exist); a
command named inline in the text may leave out its required arguments, but not use a flag that is
not there. The site is built in a subprocess (mkdocs, mkdocs-material and mkdocstrings come with
the ``docs`` extra that scripts/test.sh installs), which also exports the sample clip for the
gallery, so the build shows that what the pages play is made by this toonvec.
"""

from __future__ import annotations

import importlib.util
import os
import re
import shlex
import subprocess
import sys
import zipfile
from pathlib import Path

from conftest import REPO_ROOT
from players import missing

DOCS = REPO_ROOT / "docs"
#: The README's section headings before it was cut down (#28): each must still head a part of the manual.
OLD_README_HEADINGS = (
    "From Python", "What it does", "Commands", "Many clips at once", "The voice drives the face", "Formats",
    "On a web page, with the sound", "Face models", "Your own face from one photo", "The head turn",
    "The built-ins' drawing", "Draw your own character", "Tracking", "Measured (2 cores, no GPU)",
    "How it is checked", "Design choices",
)
#: What a synopsis writes (``[-o OUT]``, ``CLIP|TRACK.json``, ``...``): not a command to run.
SYNOPSIS = re.compile(r"\[|\\\||\||\.\.\.")


def _pages() -> list[Path]:
    return sorted(DOCS.rglob("*.md")) + [REPO_ROOT / "README.md"]


def _outside_fences(text: str) -> tuple[list[str], list[str]]:
    """(lines inside fenced code blocks, lines outside them)."""
    inside, outside, fenced = [], [], False
    for line in text.splitlines():
        if line.lstrip().startswith("```"):
            fenced = not fenced
            continue
        (inside if fenced else outside).append(line)
    return inside, outside


def _commands(line: str) -> list[list[str]]:
    """The ``toonvec`` invocations on a shell line (``a && toonvec ...``, comments dropped)."""
    try:
        words = shlex.split(line.lstrip("$ "), comments=True)
    except ValueError:
        return []
    out, current = [], []
    for word in [*words, "&&"]:
        if word in ("&&", "||", ";", "|"):
            if current and current[0] == "toonvec":
                out.append(current[1:])
            current = []
        else:
            current.append(word)
    return out


def shown_commands(text: str) -> tuple[list[list[str]], list[list[str]]]:
    """(commands in code blocks, commands in inline code) of a page; an inline one naming a placeholder
    (``toonvec COMMAND --help``) is not a command."""
    inside, outside = _outside_fences(text)
    block = [c for line in inside for c in _commands(line)]
    inline = []
    for line in outside:
        for span in re.findall(r"`(toonvec [^`]+)`", line):
            if not SYNOPSIS.search(span):
                inline += [c for c in _commands(span) if not (c and c[0].isupper())]
    return block, inline


def _known_flags(parser, command: str | None) -> set[str]:
    """The option strings of the command line and of ``command``'s subparser."""
    import argparse

    flags = set(parser._option_string_actions)
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction) and command in action.choices:
            flags |= set(action.choices[command]._option_string_actions)
    return flags


def parse_problem(argv: list[str], *, whole: bool) -> str | None:
    """What the real parser says of ``argv`` (None: it parses). ``whole=False`` (a command named in
    the text) lets required arguments and a flag's value be left out, but every flag must exist."""
    from toonvec.cli import build_parser
    from toonvec.errors import UsageError

    command = next((w for w in argv if not w.startswith("-")), None)
    parser = build_parser(command)
    flags = _known_flags(parser, command)
    unknown = [w for w in argv if w.startswith("--") and w.split("=")[0] not in flags]
    if unknown:
        return f"unknown flags {unknown}"
    try:
        parser.parse_args(argv)
    except SystemExit as stop:  # --help, --version
        return None if stop.code in (0, None) else f"exit {stop.code}"
    except UsageError as error:
        named = "the following arguments are required" in str(error) or (
            "expected one argument" in str(error) and argv[-1].startswith("-"))  # "`--turn` takes degrees"
        return None if not whole and named else str(error)
    return None


def test_every_command_shown_parses(capsys):
    failing = {}
    count = 0
    for page in _pages():
        block, inline = shown_commands(page.read_text(encoding="utf-8"))
        for argv, whole in [*((a, True) for a in block), *((a, False) for a in inline)]:
            count += 1
            problem = parse_problem(argv, whole=whole)
            if problem:
                failing[f"{page.relative_to(REPO_ROOT)}: toonvec {shlex.join(argv)}"] = problem
    capsys.readouterr()  # --help's text
    assert not failing, failing
    assert count >= 40  # the docs do show commands


def test_a_wrong_flag_in_the_docs_is_caught():
    block, inline = shown_commands("```sh\ntoonvec export a.mp4 --no-such-flag -o a.json\n```\n"
                                   "then `toonvec draw --turn 10 --colour red`, `toonvec COMMAND --help`.\n")
    assert len(inline) == 1
    assert parse_problem(block[0], whole=True) is not None
    assert parse_problem(inline[0], whole=False) is not None
    assert parse_problem(["export", "a.mp4", "--format", "gif"], whole=True) is not None
    assert parse_problem(["export", "a.mp4", "-o", "a.lottie"], whole=True) is None


def test_the_old_readme_sections_live_in_the_docs():
    headings = set()
    for page in DOCS.rglob("*.md"):
        _, outside = _outside_fences(page.read_text(encoding="utf-8"))
        headings |= {line.lstrip("#").strip() for line in outside if re.match(r"#{1,6} ", line)}
    assert [h for h in OLD_README_HEADINGS if h not in headings] == []


def test_the_site_builds_strictly(tmp_path):
    for module in ("mkdocs", "material", "mkdocstrings", "mkdocstrings_handlers.python"):
        if importlib.util.find_spec(module.split(".")[0]) is None:
            missing(f"{module} is not installed (pip install -e '.[docs]')")
    site = tmp_path / "site"
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    result = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-q", "-d", str(site)],
                            cwd=REPO_ROOT, capture_output=True, text=True, env=env, timeout=600, check=False)
    assert result.returncode == 0, result.stderr[-4000:]
    cli = (site / "cli" / "index.html").read_text(encoding="utf-8")
    for text in ("toonvec export", "toonvec track", "toonvec model", "toonvec draw", "--player-url", "dotlottie"):
        assert text in cli, text  # the parser's own help
    api = (site / "api" / "index.html").read_text(encoding="utf-8")
    assert "export_many" in api and "ExportReport" in api  # mkdocstrings read the docstrings
    errors = (site / "errors" / "index.html").read_text(encoding="utf-8")
    assert "NoFaceError" in errors and "<td>4</td>" in errors
    with zipfile.ZipFile(site / "examples" / "talk.lottie") as archive:
        assert "manifest.json" in archive.namelist()
    assert (site / "gallery" / "talking.json").stat().st_size > 10_000
    for picture in ("samples/talking-female.svg", "samples/models.png", "samples/rigs/rigs.png"):
        assert (site / picture).is_file(), picture


def test_docs_pages_exist_for_the_nav():
    nav = re.findall(r":\s*([\w/-]+\.md)\s*$", (REPO_ROOT / "mkdocs.yml").read_text(), re.MULTILINE)
    assert len(nav) >= 15
    assert [n for n in nav if not (DOCS / n).is_file()] == []
    assert Path(DOCS / "examples" / "recolour.html").is_file()


#: The two commands the README opens with, run verbatim by CI (.ci/run runs the second).
README_COMMANDS = (
    "pip install -e . && toonvec export samples/talking.mp4 --format lottie --model female -o talking.json --force",
    "bash scripts/test.sh",
)
#: A front page a newcomer reads in two minutes (#28); the rest is in docs/.
README_LIMIT = 10 * 1024


def test_the_readme_is_a_short_front_page():
    text = (REPO_ROOT / "README.md").read_text(encoding="utf-8")
    assert len(text.encode("utf-8")) <= README_LIMIT
    first_section = text[: text.index("\n## ")]
    blocks = re.findall(r"```sh\n(.*?)\n```", first_section, re.S)
    assert tuple(blocks[:2]) == README_COMMANDS
    links = re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", text)
    local = [link for link in links if "://" not in link]
    assert any(link.startswith("docs/") for link in local)
    assert [link for link in local if not (REPO_ROOT / link).exists()] == []
