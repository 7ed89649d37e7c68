"""The refinement experiment (docs/results.md): the shipped model's bench grasps, fitted to the
observed surface by ``inference/refine.py`` before scoring, against the same grasps unrefined.

    python examples/value_chain/refine_experiment.py OUT SPLIT '{"complete": true}'

The bench is the value chain's (runs/value_chain/world/bench); the JSON sets RefineParams.
"""

import json
import sys
import time
from pathlib import Path

import torch

from hug_grasp.inference.bench import run_bench
from hug_grasp.inference.predictor import Predictor
from hug_grasp.inference.refine import GraspRefiner, RefineParams

torch.set_num_threads(1)
out, split = Path(sys.argv[1]), sys.argv[2]
kw = json.loads(sys.argv[3]) if len(sys.argv) > 3 else None
predictor = Predictor.from_checkpoint(None)
refiner = None if kw is None else GraspRefiner(predictor.hand, RefineParams(**kw))
start = time.time()
table = run_bench(predictor, Path("runs/value_chain/world/bench"), out, split, 4, progress=False, refiner=refiner)
print(out, kw, f"{time.time() - start:.0f} s", f"SR {table['success_rate_pct']['mean']:.1f} %")
