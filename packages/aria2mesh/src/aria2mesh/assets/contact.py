"""Contact and solver settings shared by every generated asset and scene.

Elliptic friction cones with impratio 10 (MuJoCo's advice against slow slip in grasps), condim 4
(adds torsional friction so objects do not spin in a pinch), a 2 ms step and slightly stiff
contacts (solref 4 ms) so resting objects do not sink measurably.
"""

from __future__ import annotations

TIMESTEP = 0.002
OPTION = {"timestep": str(TIMESTEP), "cone": "elliptic", "impratio": "10", "integrator": "implicitfast"}
OBJECT_COLLISION = {
    "condim": "4",
    "friction": "0.9 0.01 0.0001",
    "solref": "0.004 1",
    "solimp": "0.95 0.99 0.001",
    "margin": "0.0005",
}
TABLE_SIZE = (0.6, 0.4, 0.02)  # half extents, metres; the top is at z = 0
TABLE = {"condim": "4", "friction": "0.9 0.01 0.0001", "solref": "0.004 1", "rgba": "0.55 0.45 0.35 1"}
