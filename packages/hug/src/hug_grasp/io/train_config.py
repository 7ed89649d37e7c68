"""``hug.train_config`` v1 (docs/formats.md): a named training configuration in a JSON file.

    {"format": "hug.train_config", "version": 1, "base": "small", "description": "...",
     "model": {"painting": false}, "train": {"landmark_weight": 0.0}}

This module reads and checks the document; ``training/configs.py`` applies it to its base.
"""

from __future__ import annotations

import json
from pathlib import Path

from hug_grasp.errors import InputError

FORMAT, VERSION = "hug.train_config", 1


def read_train_config(path: Path, bases: tuple[str, ...]) -> dict:
    """The document of ``path``; an ``InputError`` naming the file when it is not one, or its
    ``base`` (default "default") is not one of ``bases``. ``OSError`` and malformed JSON pass
    through for the caller to name the option."""
    doc = json.loads(Path(path).read_text())
    if not isinstance(doc, dict) or doc.get("format") != FORMAT or doc.get("version") != VERSION:
        raise InputError(f"{path}: expected {FORMAT} version {VERSION}")
    if doc.get("base", "default") not in bases:
        raise InputError(f"{path}: base: expected one of {', '.join(bases)}, got {doc.get('base')!r}")
    for section in ("model", "train"):
        if not isinstance(doc.get(section, {}), dict):
            raise InputError(f"{path}: {section}: expected a JSON object")
    return doc
