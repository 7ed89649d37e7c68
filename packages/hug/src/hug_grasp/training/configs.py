"""Named or file configurations for ``hug train --config``: model + training settings together.

``default`` is the paper's model and optimiser, ``small`` a CPU-sized model; the paper's
ablations ship as ``hug.train_config`` JSON files (``hug/configs/*.json``): ``no_crop``,
``no_painting``, ``no_3d_loss``, ``points_only`` and ``rgb_only``. A file names a ``base``
("default" or "small") and overrides any ``HugConfig`` field under ``model`` and any
``TrainConfig`` field under ``train``:

    {"format": "hug.train_config", "version": 1, "base": "small",
     "model": {"painting": false}, "train": {"landmark_weight": 0.0}}
"""

from __future__ import annotations

import json
from dataclasses import fields, replace
from importlib import resources
from pathlib import Path

from hug_grasp.errors import InputError
from hug_grasp.io.train_config import read_train_config
from hug_grasp.model.config import HugConfig
from hug_grasp.training.trainer import TrainConfig

# Each base: its model and the training settings it is meant for (the paper's; a CPU budget).
BASES = {"default": HugConfig, "small": HugConfig.small}
TRAIN_BASES = {"default": TrainConfig, "small": TrainConfig.small}


def shipped_configs() -> list[str]:
    """Names accepted by ``--config``: the two bases, then the shipped files."""
    files = sorted(
        p.name[: -len(".json")]
        for p in resources.files("hug_grasp.configs").iterdir()
        if p.name.endswith(".json")
    )
    return [*BASES, *files]


def load_config(name_or_path: str, base: str | None = None) -> tuple[HugConfig, TrainConfig, str]:
    """(model config, training config, a short description) of a name or a JSON file; ``base``
    replaces a file's own base (``--base small`` runs the paper's ablations on the CPU model,
    with its budget)."""
    if base is not None and base not in BASES:
        raise InputError(f"--base: expected one of {', '.join(BASES)}, got {base!r}")
    if name_or_path in BASES:
        name = base or name_or_path
        return BASES[name](), TRAIN_BASES[name](), name
    shipped = resources.files("hug_grasp.configs") / f"{name_or_path}.json"
    path = Path(str(shipped)) if shipped.is_file() else Path(name_or_path)
    try:
        doc = read_train_config(path, tuple(BASES))
    except (OSError, json.JSONDecodeError) as exc:
        raise InputError(
            f"--config {name_or_path}: expected one of {', '.join(shipped_configs())} or a "
            f"hug.train_config JSON file ({exc})"
        ) from None
    base = base or doc.get("base", "default")
    model = BASES[base]().to_json()
    for section, known in (("model", model), ("train", {f.name for f in fields(TrainConfig)})):
        unknown = set(doc.get(section, {})) - set(known)
        if unknown:
            raise InputError(f"{path}: {section}: unknown keys {', '.join(sorted(unknown))}")
    for key, value in doc.get("model", {}).items():  # nested sections (pointnext) merge key by key
        model[key] = model[key] | value if isinstance(value, dict) and isinstance(model[key], dict) else value
    try:
        train = TRAIN_BASES[base]()
        return (
            HugConfig.from_json(model),
            replace(train, **doc.get("train", {})),
            doc.get("description", path.stem)
            + (f" (on {base})" if base != doc.get("base", "default") else ""),
        )
    except (TypeError, KeyError) as exc:
        raise InputError(f"{path}: {exc}") from None
