"""Robot hands: descriptions written by the project, their configs (formats.md §11), kinematics."""
