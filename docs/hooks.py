"""MkDocs hooks: pages made from the code itself, so the manual cannot drift from it.

- ``<!-- toonvec:cli -->`` becomes the help of the real argparse parser (``toonvec.cli.build_parser``),
  the command and every subcommand; ``<!-- toonvec:exit-codes -->`` the table of exit codes the
  command line maps its errors to.
- The pictures in ``samples/`` and the schemas in ``schemas/`` are served at the same paths, and
  the sample clip is exported at build time (tracked once, then a Lottie and a .lottie from the
  track) for the gallery and the recolouring example: what the pages play is what this toonvec
  writes today.
"""

from __future__ import annotations

import argparse
import os
import tempfile
from pathlib import Path

from mkdocs.structure.files import File

ROOT = Path(__file__).resolve().parent.parent
#: Files outside docs/ the site serves at the same path.
SERVED = ("samples/talking-female.svg", "samples/talking-male.svg", "samples/models.png", "samples/turns.png",
          "samples/portraits.png", "samples/rigs/rigs.png", "schemas/face-model.schema.json",
          "schemas/track.schema.json")
#: Width of the generated help text.
HELP_COLUMNS = "100"


def on_files(files, config):
    for name in SERVED:
        files.append(File.generated(config, name, abs_src_path=str(ROOT / name)))
    for name, data in sample_exports().items():
        files.append(File.generated(config, name, content=data))
    return files


def sample_exports() -> dict[str, bytes]:
    """The sample clip as the gallery plays it: tracked once, exported from the track."""
    import toonvec
    from toonvec.tracker import save_track

    with tempfile.TemporaryDirectory() as folder:
        here = Path(folder)
        save_track(toonvec.track(ROOT / "samples" / "talking.mp4"), here / "talking.track.json")
        outputs = {"gallery/talking.json": here / "talking.json", "examples/talk.lottie": here / "talk.lottie"}
        for target in outputs.values():
            toonvec.export(here / "talking.track.json", target, model="female")
        return {name: path.read_bytes() for name, path in outputs.items()}


def on_page_markdown(markdown, page, config, files):
    if "<!-- toonvec:cli -->" in markdown:
        markdown = markdown.replace("<!-- toonvec:cli -->", cli_reference())
    if "<!-- toonvec:exit-codes -->" in markdown:
        markdown = markdown.replace("<!-- toonvec:exit-codes -->", exit_codes())
    return markdown


def cli_reference() -> str:
    """Every command's ``--help``, as the parser prints it."""
    os.environ["COLUMNS"] = HELP_COLUMNS
    from toonvec.cli import build_parser

    parser = build_parser()
    sections = ["## toonvec\n", "```text\n" + parser.format_help() + "```\n"]
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                sections += [f"## toonvec {name}\n", "```text\n" + sub.format_help() + "```\n"]
    return "\n".join(sections)


def exit_codes() -> str:
    from toonvec.cli import EXIT_CODES

    rows = ["| code | error | when |", "|---|---|---|", "| 0 | | success |", "| 1 | `ToonvecError` | any other error |"]
    for cls in EXIT_CODES:
        summary = (cls.__doc__ or "").strip().splitlines()[0]
        rows.append(f"| {cls.exit_code} | `{cls.__name__}` | {summary} |")
    rows.append("| 129, 143 | | SIGHUP, SIGTERM: stopped by that signal; nothing partial is left behind |")
    return "\n".join(rows) + "\n"
