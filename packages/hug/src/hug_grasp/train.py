"""``torchrun --nproc-per-node N -m hug_grasp.train ...``: the ``hug train`` command on every rank
(the loop is ``training/loop.py``)."""

from hug_grasp.cli.train import main

if __name__ == "__main__":
    main()
