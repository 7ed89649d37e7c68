"""The model that ships with hug: the best ``small`` checkpoint of the value chain
(docs/results.md), used when neither ``--checkpoint`` nor ``$HUG_CHECKPOINT`` names one.

``hug_small/`` is an ordinary checkpoint folder (docs/formats.md §10: model.safetensors,
checkpoint.json, hand.npz) loaded through the same checks as any other; ``MODEL_CARD.md`` says
what it was trained on, how it scores and where it fails. A build without it (a source checkout
before the first shipped model) asks for a checkpoint instead.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

SHIPPED = "hug_small"


def shipped_checkpoint() -> Path | None:
    """The shipped checkpoint folder, or None when this build carries none."""
    folder = Path(str(resources.files(__name__) / SHIPPED))
    return folder if (folder / "model.safetensors").is_file() else None
