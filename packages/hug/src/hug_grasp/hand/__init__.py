"""The canonical hand in torch: kinematics for losses and retargeting."""
