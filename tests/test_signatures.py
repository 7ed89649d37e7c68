"""No public library function takes more than five positional parameters: the ones beyond the
core are keyword-only, so a call reads by name and a reordered signature cannot silently swap
two arguments. Commands (``cli/``) too: click passes their options by name, so theirs are all
keyword-only."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOURCES = [ROOT / "packages/aria2mano/src", ROOT / "packages/aria2mesh/src", ROOT / "packages/hug/src"]
MAX_POSITIONAL = 5


def long_positional(source: str, where: str) -> list[str]:
    """``where:line name (n)`` for each public function or method of ``source`` (module and class
    level; private names skipped, ``__init__`` included) with more than MAX_POSITIONAL positional
    parameters, ``self`` and ``cls`` not counted."""
    found = []
    tree = ast.parse(source)
    bodies = [tree.body] + [node.body for node in ast.walk(tree) if isinstance(node, ast.ClassDef)]
    for body in bodies:
        for node in body:
            if not isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                continue
            if node.name.startswith("_") and node.name != "__init__":
                continue
            names = [a.arg for a in node.args.posonlyargs + node.args.args if a.arg not in ("self", "cls")]
            if len(names) > MAX_POSITIONAL:
                found.append(f"{where}:{node.lineno} {node.name} ({len(names)})")
    return found


def test_the_detector_finds_long_positional_signatures() -> None:
    source = (
        "def ok(a, b, c, d, e, *, f, g): ...\n"
        "def too_long(a, b, c, d, e, f=1): ...\n"
        "def _private(a, b, c, d, e, f): ...\n"
        "class C:\n"
        "    def __init__(self, a, b, c, d, e, f): ...\n"
        "    def method(self, a, b, c, d, e): ...\n"
    )
    assert long_positional(source, "m.py") == ["m.py:2 too_long (6)", "m.py:5 __init__ (6)"]


def test_public_functions_take_at_most_five_positional_parameters() -> None:
    found = [
        hit
        for src in SOURCES
        for path in sorted(src.rglob("*.py"))
        for hit in long_positional(path.read_text(), str(path.relative_to(ROOT)))
    ]
    assert found == []
