"""HUG-Bench: grasp evaluation in MuJoCo (protocol, metrics, oracle grasps, reports)."""
