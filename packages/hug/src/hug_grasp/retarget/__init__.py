"""Retargeting MANO grasps to robot hands (``hug retarget``)."""
