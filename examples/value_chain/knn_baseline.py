"""Does the geometry at a click decide the grasp in the training data? A nearest-neighbour
grasp transfer, scored like every method: no network, only the training pairs.

Index: every entry of a ``hug.dataset`` (the synthetic pairs), at its click (the benchmark's
kind: the labelled pixel deepest inside the object), in the view's gravity frame
(``data.samples``): a shape descriptor of the observed points near the click and the entry's
grasp relative to it. Descriptor: the 5th, 25th, 50th, 75th and 95th percentiles of the x, y
and z coordinates (gravity frame, relative to the click) of the ``--near`` crop points nearest
the click, each dimension standardised over the index (15 numbers).

Prediction for a benchmark click: the K index entries whose descriptors are nearest, their
grasps placed at this click in this view's gravity frame. The training pairs hold every
verified grasp of each (view, object), so the nearest entries are mostly the grasps of the
most similar training object seen the most similar way. It is scored by ``hug bench``'s own
code (``evaluation.bench.run_bench``: every sample of every view, K per view), so its SR sits
beside the model's and the heuristic's; like them it never sees a benchmark object.

    python examples/value_chain/knn_baseline.py DATASET BENCH OUT [--split val] [-k 10]
        [--method knn|flow]

``--method flow`` trains a small conditional flow on the same index instead (an MLP from the
noised state, the flow time and the standardised descriptor to the velocity; rectified flow,
x_t = (1 - t) x0 + t noise as in ``training/``) and samples it with 50 Euler steps: whether a
network learns from these 15 numbers what the lookup reads off them.
"""

from __future__ import annotations

import json
from pathlib import Path

import click
import numpy as np
from tqdm import tqdm

from hug_grasp.data.dataset import open_datasets
from hug_grasp.data.grasp_state import GROUPS
from hug_grasp.data.samples import SampleParams, to_model_frame
from hug_grasp.data.stream import GraspStream, StreamParams
from hug_grasp.evaluation.bench import run_bench
from hug_grasp.hand.posing import HandPosing
from hug_grasp.io.canonical_hand import load_canonical_hand
from hug_grasp.prediction.numpy_predictor import grasps_from_states

PARAMS = SampleParams(n_points=1024, radius_m=0.15, random_query=False, frame="gravity")
PERCENTILES = (5, 25, 50, 75, 95)


def descriptor(points: np.ndarray, query: np.ndarray, near: int) -> np.ndarray:
    """(15,) percentiles of the ``near`` points nearest ``query`` (model frame), per axis."""
    rel = points.astype(np.float64) - query
    local = rel[np.argsort(np.square(rel).sum(1))[:near]]
    return np.percentile(local, PERCENTILES, axis=0).T.reshape(-1)


class KnnPredictor:
    """``GraspPredictor`` of the nearest index entries (module docstring)."""

    def __init__(self, descriptors: np.ndarray, states: np.ndarray, hand, near: int) -> None:
        self.mean, self.std = descriptors.mean(0), descriptors.std(0) + 1e-9
        self.index, self.states, self.near = (descriptors - self.mean) / self.std, states, near
        self.posing, self.hand = HandPosing(hand), hand
        self.hand_checksum, self.side = hand.checksum, hand.side

    @property
    def sample_params(self) -> SampleParams:
        return PARAMS

    def sample_grasps(self, inputs: dict, samples: int, steps: int = 50, seed: int = 0) -> dict:
        inputs = to_model_frame(inputs, inputs.get("up"), "gravity")
        d = (descriptor(inputs["points"], inputs["query"], self.near) - self.mean) / self.std
        nearest = np.argsort(np.square(self.index - d).sum(1))[:samples]
        zero, one = np.zeros(self.states.shape[1]), np.ones(self.states.shape[1])
        return grasps_from_states(self.states[nearest], inputs, mean=zero, std=one, posing=self.posing)


class FlowPredictor(KnnPredictor):
    """``GraspPredictor`` of a conditional flow trained on the index (``--method flow``)."""

    def __init__(
        self, descriptors, states, hand, near: int, *, steps: int, balanced: bool = False, seed: int = 0
    ) -> None:
        import torch
        from torch import nn

        super().__init__(descriptors, states, hand, near)
        self.state_mean, self.state_std = states.mean(0), states.std(0) + 1e-6
        x = torch.tensor((states - self.state_mean) / self.state_std, dtype=torch.float32)
        c = torch.tensor(self.index, dtype=torch.float32)
        torch.manual_seed(seed)
        dim = x.shape[1]
        self.net = nn.Sequential(
            nn.Linear(dim + 1 + c.shape[1], 512),
            nn.SiLU(),
            nn.Linear(512, 512),
            nn.SiLU(),
            nn.Linear(512, 512),
            nn.SiLU(),
            nn.Linear(512, dim),
        )
        opt = torch.optim.AdamW(self.net.parameters(), lr=1e-3, weight_decay=1e-4)
        for _ in tqdm(range(steps), desc="flow"):
            rows = torch.randint(len(x), (256,))
            x0, t = x[rows], torch.rand(256, 1)
            noise = torch.randn_like(x0)
            x_t = (1 - t) * x0 + t * noise
            error = (self.net(torch.cat([x_t, t, c[rows]], 1)) - (noise - x0)).square()
            # balanced: each group of the state (wrist translation, rotation, fingers) weighs
            # the same, instead of each of the 99 numbers (the fingers' 90 otherwise dominate)
            parts = torch.split(error, list(GROUPS), 1) if balanced else [error]
            loss = sum(p.mean() for p in parts) / len(parts)
            opt.zero_grad()
            loss.backward()
            opt.step()
        self.net.eval()

    def sample_grasps(self, inputs: dict, samples: int, steps: int = 50, seed: int = 0) -> dict:
        import torch

        inputs = to_model_frame(inputs, inputs.get("up"), "gravity")
        d = (descriptor(inputs["points"], inputs["query"], self.near) - self.mean) / self.std
        gen = torch.Generator().manual_seed(seed)
        x = torch.randn(samples, self.states.shape[1], generator=gen)
        c = torch.tensor(d, dtype=torch.float32).expand(samples, -1)
        with torch.no_grad():
            for k in range(steps):
                t = torch.full((samples, 1), 1.0 - k / steps)
                x = x - self.net(torch.cat([x, t, c], 1)) / steps
        return grasps_from_states(
            x.numpy().astype(np.float64), inputs, mean=self.state_mean, std=self.state_std, posing=self.posing
        )


def build_index(dataset: Path, near: int) -> tuple[np.ndarray, np.ndarray]:
    """Descriptors (N, 15) and grasp states (N, 99) of every entry at its click."""
    datasets = open_datasets([dataset])
    stream = GraspStream(datasets, StreamParams(PARAMS, shuffle_buffer=0))
    descriptors, states = [], []
    for sample in tqdm(stream, desc="index", total=datasets[0].doc.get("counts", {}).get("entries")):
        descriptors.append(descriptor(sample["points"], sample["query"], near))
        states.append(sample["target"].astype(np.float64))
    return np.array(descriptors), np.array(states)


@click.command()
@click.argument("dataset", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.argument("bench", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.argument("out", type=click.Path(path_type=Path))
@click.option("--split", default="val", show_default=True, help="The benchmark split to score.")
@click.option("-k", "--samples", default=10, show_default=True, help="Grasps per view and object.")
@click.option("--near", default=256, show_default=True, help="Crop points the descriptor describes.")
@click.option("--method", type=click.Choice(["knn", "flow"]), default="knn", show_default=True)
@click.option("--flow-steps", default=5000, show_default=True, help="Training steps (batch 256), flow.")
@click.option("--balanced", is_flag=True, help="Flow: each state group weighs the same in the loss.")
def main(
    dataset: Path,
    bench: Path,
    out: Path,
    split: str,
    samples: int,
    near: int,
    method: str,
    flow_steps: int,
    balanced: bool,
) -> None:
    """Score the nearest-neighbour grasp transfer on a benchmark split (module docstring)."""
    index = out / f"index_near{near}.npz"
    if index.exists():
        saved = np.load(index)
        descriptors, states = saved["descriptors"], saved["states"]
    else:
        descriptors, states = build_index(dataset, near)
        out.mkdir(parents=True, exist_ok=True)
        np.savez(index, descriptors=descriptors, states=states)
    hand = load_canonical_hand(bench / "hand.npz")
    if method == "knn":
        predictor, name = KnnPredictor(descriptors, states, hand, near), f"{split}_k{samples}"
    else:
        predictor = FlowPredictor(descriptors, states, hand, near, steps=flow_steps, balanced=balanced)
        name = f"flow{flow_steps}{'_balanced' if balanced else ''}_{split}_k{samples}"
    produced = {"method": method, "dataset": str(dataset), "entries": len(states), "near": near}
    if method == "flow":
        produced |= {"flow_steps": flow_steps, "balanced": balanced}
    table = run_bench(predictor, bench, out / name, split=split, samples=samples, produced_by=produced)
    click.echo(json.dumps(table.get("success_rate_pct"), indent=None))


if __name__ == "__main__":
    main()
