"""The package's shape: one direction of data flow, a leaf of contracts, small modules.

Read from the source with ``ast`` (imports inside functions count too), so a
lazy import cannot hide an arrow that points the wrong way.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "toonvec"
#: Largest module, in lines.
MAX_LINES = 400


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imports(path: Path) -> set[str]:
    """toonvec modules that ``path`` imports, anywhere in the file."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.startswith("toonvec"))
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.startswith("toonvec"):
                found.add(target)
                for alias in node.names:  # "from . import x" may name a submodule
                    candidate = f"{target}.{alias.name}"
                    if _exists(candidate):
                        found.add(candidate)
    return {m for m in found if m != name}


def _exists(module: str) -> bool:
    relative = Path(*module.split(".")[1:])
    return (PACKAGE / relative).with_suffix(".py").is_file() or (PACKAGE / relative / "__init__.py").is_file()


def _graph() -> dict[str, set[str]]:
    return {_module_name(p): _imports(p) for p in PACKAGE.rglob("*.py")}


def _reaches(graph: dict[str, set[str]], start: str, goal: str) -> bool:
    seen, todo = set(), [start]
    while todo:
        node = todo.pop()
        for nxt in graph.get(node, ()):
            if nxt == goal:
                return True
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return False


def _in(module: str, *packages: str) -> bool:
    return any(module == p or module.startswith(p + ".") for p in packages)


def test_no_import_cycles() -> None:
    graph = _graph()
    # A package importing its own submodules (its __init__ re-exporting them) is not a cycle.
    edges = {m: {t for t in targets if not _in(t, m) and not _in(m, t)} for m, targets in graph.items()}
    cycles = sorted(m for m in edges if _reaches(edges, m, m))
    assert not cycles, cycles


def test_the_contracts_are_a_leaf() -> None:
    assert _graph()["toonvec.contracts"] == set()


@pytest.mark.parametrize(
    ("lower", "forbidden"),
    [
        (("toonvec.tracker", "toonvec.transform", "toonvec.draw", "toonvec.model", "toonvec.rig"),
         ("toonvec.formats", "toonvec.pipeline", "toonvec.job", "toonvec.api", "toonvec.cli")),
        (("toonvec.formats",), ("toonvec.pipeline", "toonvec.job", "toonvec.api", "toonvec.cli")),
        (("toonvec.pipeline", "toonvec.job", "toonvec.api"), ("toonvec.cli",)),
        (("toonvec.tracker",), ("toonvec.transform", "toonvec.draw", "toonvec.model")),
        (("toonvec.transform",), ("toonvec.draw",)),
        (("toonvec.rig",), ("toonvec.tracker", "toonvec.transform")),
    ],
)
def test_data_flows_one_way(lower: tuple[str, ...], forbidden: tuple[str, ...]) -> None:
    wrong = sorted(
        f"{module} -> {target}"
        for module, targets in _graph().items()
        if _in(module, *lower)
        for target in targets
        if _in(target, *forbidden)
    )
    assert not wrong, wrong


def test_no_module_is_over_the_limit() -> None:
    long = {p.name: n for p in PACKAGE.rglob("*.py") if (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert not long, long


def test_importing_toonvec_does_no_work() -> None:
    """No model, no OpenCV, no dlib at import: a script that only wants a model file stays fast."""
    code = "import sys, toonvec; print(sorted(m for m in ('dlib', 'cv2', 'lxml') if m in sys.modules))"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "[]"


def test_the_api_functions_stay_functions_whatever_is_imported() -> None:
    code = ("import toonvec, toonvec.formats.lottie, toonvec.formats.registry, toonvec.job, toonvec.pipeline, "
            "toonvec.tracker, toonvec.tracker.trackfile, toonvec.cli; "
            "print(callable(toonvec.export), callable(toonvec.track), callable(toonvec.load_model))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "True True True"
