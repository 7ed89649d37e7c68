"""Protocol rollouts per second: batched ``mujoco.rollout`` against a plain per-step Python loop.

A procedural object and its oracle-like candidate grasps run through the real protocol (pre-grasp,
approach while closing, squeeze, 0.5 m lift, hold; 2 ms steps). The same grasps are simulated by
(a) a Python loop calling ``mj_step`` and writing the controls every step, one thread, and
(b) ``mujoco.rollout`` with one and with two threads. Reported: rollouts per second, the ratio to
the Python loop, and the time 600 rollouts (the paper's val size) would take.

    python packages/aria2mesh/benchmarks/bench_rollouts.py HAND.npz SIM_HAND_DIR OBJECT_DIR [--out DIR]
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco
import numpy as np
from mujoco import rollout

from aria2mesh.bench.protocol import GraspSim
from aria2mesh.io.canonical_hand import load_canonical_hand


def python_loop(sim: GraspSim, starts: np.ndarray, controls: np.ndarray) -> np.ndarray:
    m = sim.model
    data = mujoco.MjData(m)
    final = np.empty_like(starts)
    for k in range(len(starts)):
        mujoco.mj_setState(m, data, starts[k], mujoco.mjtState.mjSTATE_FULLPHYSICS)
        for ctrl in controls[k]:
            data.ctrl[:] = ctrl
            mujoco.mj_step(m, data)
        mujoco.mj_getState(m, data, final[k], mujoco.mjtState.mjSTATE_FULLPHYSICS)
    return final


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("hand", type=Path)
    parser.add_argument("sim_hand", type=Path)
    parser.add_argument("object_dir", type=Path)
    parser.add_argument("--grasps", type=int, default=16)
    parser.add_argument(
        "--bench",
        type=Path,
        default=None,
        help="take the object's oracle grasps from this benchmark (contact-rich trials)",
    )
    parser.add_argument("--out", type=Path, default=Path("out/benchmarks"))
    args = parser.parse_args()
    hand = load_canonical_hand(args.hand)
    sim = GraspSim(args.object_dir / "object.xml", args.sim_hand, hand)
    rng = np.random.default_rng(0)
    from scipy.spatial.transform import Rotation

    n = args.grasps
    pos = rng.normal(scale=0.02, size=(n, 3)) + np.array([0.0, 0.0, 0.12])
    rot = Rotation.random(n, random_state=1).as_matrix()
    fingers = np.broadcast_to(np.eye(3), (n, 15, 3, 3)).copy()
    source = "random wrist poses, open hand"
    if args.bench is not None:
        from aria2mesh.bench.benchmark import read_bench
        from aria2mesh.bench.evaluate import to_sim_frame
        from aria2mesh.io.grasps import read_grasps

        doc = read_bench(args.bench)
        obj = next(o for o in doc["objects"] if o["name"] == args.object_dir.name)
        oracle = read_grasps(args.bench / doc["oracle"]["file"])
        sel = np.nonzero(oracle.object_id == obj["name"])[0]
        sel = np.resize(sel, n)  # repeat to the batch size
        pos, rot = to_sim_frame(
            sim, np.array(obj["T_world_object"]), oracle.wrist_position[sel], oracle.wrist_rotation[sel]
        )
        fingers = oracle.finger_rotations[sel]
        source = "the benchmark's oracle grasps (grasp, squeeze, lift)"
    starts, controls = sim.prepare(pos, rot, fingers, hand["palm_axes"])
    steps = controls.shape[1]
    rows = []
    t0 = time.perf_counter()
    ref = python_loop(sim, starts, controls)
    base = n / (time.perf_counter() - t0)
    rows.append(("python loop, 1 thread", base))
    for threads in (1, 2):
        datas = [mujoco.MjData(sim.model) for _ in range(threads)]
        rollout.rollout(sim.model, datas, starts[:2], controls[:2])  # warm up the pool
        t0 = time.perf_counter()
        state, _ = rollout.rollout(sim.model, datas, starts, controls)
        rows.append(
            (f"mujoco.rollout, {threads} thread{'s' if threads > 1 else ''}", n / (time.perf_counter() - t0))
        )
        # Same physics; the solver's warm start differs, and contact-rich trajectories drift apart.
        drift = float(np.abs(state[:, -1, 1 : 1 + sim.model.nq] - ref[:, 1 : 1 + sim.model.nq]).max())
    lines = [
        f"{n} rollouts of {steps} steps ({steps * sim.model.opt.timestep:.1f} s simulated), "
        f"object {args.object_dir.name}, {source}",
        "",
        "| runner | rollouts/s | × python loop | 600 rollouts |",
        "|---|---:|---:|---:|",
        *[f"| {name} | {r:.1f} | {r / base:.2f} | {600 / r:.0f} s |" for name, r in rows],
    ]
    lines.append(f"\nLargest final qpos difference between the runners: {drift:.2e}")
    text = "\n".join(lines)
    print(text)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "rollouts.md").write_text(text + "\n")


if __name__ == "__main__":
    main()
