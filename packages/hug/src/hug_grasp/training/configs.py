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
import math
from dataclasses import asdict, fields, replace
from importlib import resources
from pathlib import Path
from typing import cast

from hug_grasp.errors import InputError
from hug_grasp.io.train_config import read_train_config
from hug_grasp.model.config import HugConfig, PointNeXtConfig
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


def _nullable(*classes: type) -> set[str]:
    """The fields of these dataclasses that may be null (annotated ``... | None``)."""
    return {f.name for c in classes for f in fields(c) if "None" in str(f.type)}


def _same_type(value: object, default: object, where: str, nullable: set[str]) -> None:
    """``value`` from a config file is of the type of the field's ``default``, else InputError:
    an int is a float; a list matches a tuple or list, each element like the default's first;
    objects key by key; null only where the field is in ``nullable``."""
    if value is None and where.rsplit(".", 1)[-1] in nullable:
        return
    if isinstance(default, bool) or isinstance(value, bool):
        ok = isinstance(value, bool) and isinstance(default, bool)
    elif isinstance(default, float):
        ok = isinstance(value, int | float) and math.isfinite(value)
    elif isinstance(default, int):
        ok = isinstance(value, int)
    elif isinstance(default, str):
        ok = isinstance(value, str)
    elif isinstance(default, list | tuple):
        ok = isinstance(value, list)
        if ok and default:  # a list of the default's element type (its length may differ)
            for k, v in enumerate(cast(list, value)):  # ok: a list
                _same_type(v, default[0], f"{where}[{k}]", nullable)
    elif isinstance(default, dict):
        ok = isinstance(value, dict)
        if ok:
            for key, v in cast(dict, value).items():  # ok: a dict
                if key in default:
                    _same_type(v, default[key], f"{where}.{key}", nullable)
    else:  # a field whose default is null takes what the model code checks itself
        ok = True
    if not ok:
        expected = (
            "a finite number"
            if isinstance(default, float) and not isinstance(default, bool)
            else ("a list" if isinstance(default, list | tuple) else type(default).__name__)
        )
        raise InputError(f"{where}: expected {expected} like the default {default!r}, got {value!r}")


def load_config(config: str, base: str | None = None) -> tuple[HugConfig, TrainConfig, str]:
    """(model config, training config, a short description) of ``config``, a name or a JSON file;
    ``base`` replaces a file's own base (``--base small`` runs the paper's ablations on the CPU
    model, with its budget)."""
    if base is not None and base not in BASES:
        raise InputError(f"base: expected one of {', '.join(BASES)}, got {base!r}", param="base")
    if config in BASES:
        name = base or config
        return BASES[name](), TRAIN_BASES[name](), name
    shipped = resources.files("hug_grasp.configs") / f"{config}.json"
    path = Path(str(shipped)) if shipped.is_file() else Path(config)
    try:
        doc = read_train_config(path, tuple(BASES))
    except (OSError, json.JSONDecodeError) as exc:
        raise InputError(
            f"config {config}: expected one of {', '.join(shipped_configs())} or a "
            f"hug.train_config JSON file ({exc})",
            param="config",
        ) from None
    base = base or doc.get("base", "default")
    model = BASES[base]().to_json()
    train_defaults = asdict(TRAIN_BASES[base]())
    nullable = _nullable(HugConfig, TrainConfig, PointNeXtConfig)
    for section, defaults in (("model", model), ("train", train_defaults)):
        if not isinstance(doc.get(section, {}), dict):
            raise InputError(f"{path}: {section}: expected an object of fields, got {doc[section]!r}")
        unknown = set(doc.get(section, {})) - set(defaults)
        if unknown:
            raise InputError(f"{path}: {section}: unknown keys {', '.join(sorted(unknown))}")
        for key, value in doc.get(section, {}).items():
            _same_type(value, defaults[key], f"{path}: {section}.{key}", nullable)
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
