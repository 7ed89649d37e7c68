"""Checkpoints (``hug.checkpoint`` v1, docs/formats.md §10): safetensors weights + JSON.

Weights are only ever read from safetensors, never from a pickled torch file. The frozen DINOv2
backbone is not stored (its file is given at run time). A checkpoint folder is written under a
temporary name and renamed into place, so a crash never leaves one that looks complete; every
file's sha256 is recorded in ``config.json`` and checked on loading. A training run's
``trainer_state.*`` (what ``--resume`` continues from) is read and written here too. Equal
tensors give byte-identical safetensors files. Nothing here imports torch: weights are read as
NumPy arrays (the torch predictor and the trainer make tensors of them), so the NumPy engine
loads a checkpoint through the same checks.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import struct
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from safetensors import SafetensorError
from safetensors.numpy import load_file, save_file

from hug_grasp import __version__
from hug_grasp.errors import InputError
from hug_grasp.io.atomic import atomic_dir, atomic_path, write_json
from hug_grasp.model.config import HugConfig, check_guidance

if TYPE_CHECKING:
    import torch

    from hug_grasp.data.normalise import Normaliser

FORMAT, VERSION = "hug.checkpoint", 1
BACKBONE_PREFIX = "scene.image.vit."  # frozen DINOv2 weights: not stored


@dataclass(frozen=True)
class Checkpoint:
    config: HugConfig
    weights: dict[str, np.ndarray]
    state_mean: np.ndarray  # (99,) float32: the normalisation statistics of the grasp state
    state_std: np.ndarray  # (99,) float32
    doc: dict
    folder: Path

    def sampling_guidance(self, override: float | None = None) -> float:
        """The guidance scale to sample with: ``override``, else config.json's
        ``sampling.guidance`` (1, no guidance, when absent), checked against the model
        (``model.config.check_guidance``; the error names the file when it comes from it)."""
        if override is not None:
            check_guidance(override, self.config)
            return float(override)
        value = self.doc.get("sampling", {}).get("guidance", 1.0)
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise InputError(
                f"{self.folder / 'config.json'}: sampling.guidance: expected a number, got {value!r}"
            )
        try:
            check_guidance(float(value), self.config)
        except InputError as exc:
            raise InputError(f"{self.folder / 'config.json'}: sampling.{exc}") from None
        return float(value)

    @property
    def hand_file(self) -> Path | None:
        """The canonical hand the model was trained for, when the checkpoint carries it."""
        path = self.folder / "hand.npz"
        return path if path.is_file() else None


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def save_checkpoint(
    folder: str | os.PathLike[str],
    weights: dict[str, torch.Tensor],
    config: HugConfig,
    normaliser: Normaliser,
    hand_checksum: str,
    *,
    side: str,
    step: int = 0,
    train: dict | None = None,
    ema: bool = False,
    seed: int | None = None,
    hand_file: str | os.PathLike[str] | None = None,
    extra: dict | None = None,
) -> Path:
    """Write a checkpoint folder atomically; ``hand_file`` (the training hand.npz) is copied in,
    so that prediction can pose the hand without the dataset; ``extra`` keys join config.json."""
    folder = Path(folder)
    with atomic_dir(folder) as tmp:  # the old checkpoint is replaced only once the new one is complete
        stored = {k: _array(v) for k, v in weights.items() if not k.startswith(BACKBONE_PREFIX)}
        write_safetensors(tmp / "model.safetensors", stored, "weights")
        if hand_file is not None:
            shutil.copyfile(hand_file, tmp / "hand.npz")
        header = json.dumps({"format": FORMAT, "version": VERSION, "part": "normalization"})
        stats = {
            "state_mean": _array(normaliser.mean).astype(np.float32),
            "state_std": _array(normaliser.std).astype(np.float32),
        }
        reference = np.array("query_point")  # the translation is the wrist minus the query point
        # numpy's stub lets **stats fill savez's allow_pickle (its keys are the arrays' names).
        np.savez(tmp / "normalization.npz", header=np.array(header), translation_reference=reference, **stats)  # pyright: ignore[reportArgumentType]
        doc = {
            "format": FORMAT,
            "version": VERSION,
            "model": config.to_json(),
            "train": train or {},
            "sampling": {"steps": 50, "solver": "euler", "guidance": 1.0},
            "step": step,
            "ema": ema,
            "hand_checksum": hand_checksum,
            "side": side,
            "seed": seed,
            "created_by": f"hug {__version__}",
            "created_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
            **(extra or {}),
            "files": {p.name: _sha256(p) for p in sorted(tmp.iterdir())},
        }
        (tmp / "config.json").write_text(json.dumps(doc, indent=2) + "\n")
    return folder


def load_checkpoint(folder: str | os.PathLike[str], hand_checksum: str | None = None) -> Checkpoint:
    """Read and check a checkpoint; ``hand_checksum`` refuses one trained for another hand."""
    folder = Path(folder)
    path = folder / "config.json"
    try:
        doc = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise InputError(f"{path}: expected a hug checkpoint folder ({exc})") from None
    if doc.get("format") != FORMAT or doc.get("version") != VERSION:
        raise InputError(
            f"{path}: expected {FORMAT} version {VERSION}, got {doc.get('format')!r} {doc.get('version')!r}"
        )
    for name, digest in doc.get("files", {}).items():
        if not (folder / name).is_file() or _sha256(folder / name) != digest:
            raise InputError(f"{folder / name}: missing or changed since the checkpoint was written")
    if hand_checksum is not None and doc.get("hand_checksum") != hand_checksum:
        raise InputError(
            f"{path}: trained for hand {str(doc.get('hand_checksum'))[:12]}, not {hand_checksum[:12]}"
        )
    try:
        weights = load_file(folder / "model.safetensors")
    except (SafetensorError, OSError) as exc:
        raise InputError(f"{folder / 'model.safetensors'}: not a safetensors file ({exc})") from None
    with np.load(folder / "normalization.npz", allow_pickle=False) as z:
        mean, std = z["state_mean"], z["state_std"]
    try:
        config = HugConfig.from_json(doc["model"])
    except InputError as exc:
        raise InputError(f"{path}: {exc}") from None
    return Checkpoint(config, weights, mean, std, doc, folder)


def _array(tensor: torch.Tensor) -> np.ndarray:
    return tensor.detach().contiguous().cpu().numpy()


def write_safetensors(path: Path, tensors: dict[str, np.ndarray], part: str) -> None:
    """``tensors`` as a safetensors file marked as this format's ``part``, byte for byte the same
    for the same tensors: the library writes its JSON header's keys in hash order, which
    differs from process to process, so they are sorted afterwards (same length, same data)."""
    with atomic_path(path) as tmp:  # under the user's umask (the library's own file is 0600)
        save_file(tensors, tmp, metadata={"format": FORMAT, "version": str(VERSION), "part": part})
        with open(tmp, "r+b") as f:
            (length,) = struct.unpack("<Q", f.read(8))
            header = json.loads(f.read(length))
            canonical = json.dumps(header, sort_keys=True, separators=(",", ":")).encode()
            if len(canonical) <= length:  # always: the same content, compact
                f.seek(8)
                f.write(canonical.ljust(length, b" "))


def save_trainer_state(folder: Path, tensors: dict[str, torch.Tensor], doc: dict) -> None:
    """``trainer_state.safetensors`` (raw weights, EMA, optimiser, generator) and
    ``trainer_state.json`` (step, scheduler, optimiser settings, training config)."""
    folder.mkdir(parents=True, exist_ok=True)
    with atomic_path(folder / "trainer_state.safetensors") as tmp:
        write_safetensors(tmp, {k: _array(v) for k, v in tensors.items()}, "trainer_state")
    write_json(
        folder / "trainer_state.json", {"format": FORMAT, "version": VERSION, "part": "trainer_state", **doc}
    )


def load_trainer_state(folder: Path) -> tuple[dict[str, np.ndarray], dict]:
    """(arrays, document) of ``save_trainer_state``; an ``InputError`` naming the file when
    either is not a trainer state."""
    path = folder / "trainer_state.json"
    try:
        doc = json.loads(path.read_text())
        tensors = load_file(folder / "trainer_state.safetensors")
    except (OSError, json.JSONDecodeError, SafetensorError) as exc:
        raise InputError(f"{folder}: not a readable trainer state ({exc})") from None
    if doc.get("format") != FORMAT or doc.get("part") != "trainer_state":
        raise InputError(f"{path}: expected a {FORMAT} trainer state")
    return tensors, doc
