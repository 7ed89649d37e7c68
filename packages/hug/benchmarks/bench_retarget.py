"""Retargeting time and accuracy: ours (batched Levenberg–Marquardt) against dex-retargeting.

For each shipped hand, 64 random joint configurations within the limits give reachable
fingertip targets (forward kinematics of our description); each solver starts from its own
default and reports the fingertip error. Ours: one batch of 64, and 64 calls of one grasp.
dex-retargeting (where it installs): its ``position`` optimiser (NLopt SLSQP) on the vendor's
URDF (``--vendor DIR``, the shared robot_hands folder), one call per grasp as it is designed,
fingertip targets only for both.

    python packages/hug/benchmarks/bench_retarget.py [--vendor ../shared/reference/robot_hands]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import platform
import time
from pathlib import Path

import numpy as np
import torch

from hug_grasp.retarget.solver import RobotHand, retarget
from hug_grasp.robots.config import load_robot_hand, read_robot_hand

VENDOR = {
    "ability": ("ability_hand/dex-urdf/ability_hand_right.urdf", "", "base_link"),
    "wuji": ("wuji_hand/urdf/right.urdf", "right_", "right_palm_link"),
}


def fingertips_only(name: str, out: Path, urdf: Path | None = None, prefix: str = "", palm: str = "palm"):
    """Our config for ``name`` with fingertip correspondences only; with ``urdf``, moved onto the
    vendor's description (joint names with ``prefix``, WUJI's ``finger<i>_tip_link`` tips)."""
    doc = json.loads(Path(load_robot_hand(name).path).read_text())
    ours = Path(load_robot_hand(name).path).parent / doc["description"]["urdf"]
    tips = doc["tip_links"]
    doc["correspondences"] = [c for c in doc["correspondences"] if c["link"] in tips.values()]
    doc["description"]["urdf"] = str((urdf or ours).resolve())
    if urdf is not None:
        vendor_tip = {
            link: prefix + (f"finger{i}_tip_link" if name == "wuji" else link)
            for i, link in enumerate(tips.values(), start=1)
        }
        doc["palm_link"] = palm
        doc["tip_links"] = {f: vendor_tip[link] for f, link in tips.items()}
        for c in doc["correspondences"]:
            c["link"] = vendor_tip[c["link"]]
        for j in doc["joints"]:
            j["name"] = prefix + j["name"]
        for c in doc["coupled"]:
            c["name"], c["source"] = prefix + c["name"], prefix + c["source"]
    path = out / f"{name}_{'vendor' if urdf else 'ours'}.json"
    path.write_text(json.dumps(doc))
    return RobotHand(read_robot_hand(path))


def summary(seconds: float, errors: np.ndarray) -> dict:
    return {
        "ms_per_grasp": 1000 * seconds,
        "tip_error_median_mm": 1000 * float(np.median(errors)),
        "tip_error_max_mm": 1000 * float(errors.max()),
    }


def row(hand: str, solver: str, s: dict) -> str:
    return (
        f"| {hand} | {solver} | {s['ms_per_grasp']:.2f} | {s['tip_error_median_mm']:.3f} |"
        f" {s['tip_error_max_mm']:.3f} |"
    )


def tip_errors(hand: RobotHand, q: np.ndarray, targets: np.ndarray) -> np.ndarray:
    return np.linalg.norm(hand.points(q) - targets, axis=-1)


def dex_solve(hand: RobotHand, targets: np.ndarray) -> tuple[np.ndarray, float]:
    from dex_retargeting.retargeting_config import RetargetingConfig

    config = RetargetingConfig(
        type="position",
        urdf_path=str(hand.config.urdf),
        target_joint_names=hand.config.joints,
        target_link_names=list(hand.config.tip_links.values()),
        target_link_human_indices=np.arange(len(hand.config.tip_links)),
        low_pass_alpha=1.0,
    )
    dex = config.build()
    index = [dex.joint_names.index(name) for name in hand.config.joints]
    start = time.perf_counter()
    q = np.array([dex.retarget(t)[index] for t in targets])
    return q, (time.perf_counter() - start) / len(targets)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vendor", type=Path, default=Path("../shared/reference/robot_hands"))
    parser.add_argument("--out", type=Path, default=Path("out/benchmarks"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    rows, doc = [], {}
    for name in ("ability", "wuji"):
        hand = fingertips_only(name, args.out)
        g = torch.Generator().manual_seed(0)
        fractions = torch.rand(64, len(hand.lower), generator=g, dtype=torch.float64).numpy()
        q_true = hand.lower + (hand.upper - hand.lower) * fractions
        targets = hand.points(q_true)
        retarget(hand, targets[:2])  # warm-up
        start = time.perf_counter()
        batch = retarget(hand, targets)
        t_batch = (time.perf_counter() - start) / 64
        start = time.perf_counter()
        single = np.concatenate([retarget(hand, targets[k : k + 1]).q for k in range(64)])
        t_single = (time.perf_counter() - start) / 64
        e_batch, e_single = tip_errors(hand, batch.q, targets), tip_errors(hand, single, targets)
        entry = {"ours_batch64": summary(t_batch, e_batch), "ours_single": summary(t_single, e_single)}
        rows += [
            row(name, "ours, batch of 64", entry["ours_batch64"]),
            row(name, "ours, one grasp per call", entry["ours_single"]),
        ]
        urdf, prefix, palm = VENDOR[name]
        if importlib.util.find_spec("dex_retargeting") is not None and (args.vendor / urdf).is_file():
            vendor = fingertips_only(name, args.out, args.vendor / urdf, prefix, palm)
            vendor_targets = vendor.points(q_true)
            q_dex, t_dex = dex_solve(vendor, vendor_targets)
            entry["dex_retargeting"] = summary(t_dex, tip_errors(vendor, q_dex, vendor_targets))
            rows.append(row(name, "dex-retargeting (vendor URDF)", entry["dex_retargeting"]))
        doc[name] = entry
    machine = f"{platform.machine()}, {os.cpu_count()} cores"
    lines = [
        f"retargeting on {machine}, 64 reachable fingertip targets per hand",
        "",
        "| hand | solver | ms per grasp | tip error median mm | max mm |",
        "|---|---|---:|---:|---:|",
        *rows,
    ]
    (args.out / "retarget.json").write_text(json.dumps({"machine": machine, **doc}, indent=2) + "\n")
    (args.out / "retarget.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
