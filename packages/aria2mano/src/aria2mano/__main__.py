"""``python -m aria2mano``: the same as the command line."""

from aria2mano.cli import main

main()
