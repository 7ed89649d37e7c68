"""aria2mano: egocentric recordings to a MANO grasp dataset."""

__version__ = "0.1.0"
