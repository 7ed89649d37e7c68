"""``python -m hug_grasp``: the same as the command line."""

from hug_grasp.cli import main

main()
