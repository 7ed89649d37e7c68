"""What the paper reports about its model, for comparison with ours (``hug model-info``)."""

from __future__ import annotations

# Per-module counts the paper reports (its model section); None where it gives none.
PAPER_COUNTS = {
    "image encoder": 86_583_552,
    "PointNeXt": 15_587_776,
    "flow transformer": 37_682_374,
}
COUNT_NOTES = {
    "image encoder": "the reg4 layout at 224 (model/vit.py) has no mask token and 256 (not 1 + 37x37) "
    "position rows; the weights are the same",
    "PointNeXt": "PointNeXt-B depth at width 64 (openpoints' layout: 15,259,072 with the whole "
    "decoder), decoded only to the 256-token level; the paper's count is 328,704 above the whole "
    "U-Net (one 640->512 projection?)",
}
