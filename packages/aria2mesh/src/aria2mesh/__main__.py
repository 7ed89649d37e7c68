"""``python -m aria2mesh``: the same as the command line."""

from aria2mesh.cli import main

main()
