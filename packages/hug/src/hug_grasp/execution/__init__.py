"""From retargeted grasps to motion: execution plans, and their run on a simulated or real robot."""
