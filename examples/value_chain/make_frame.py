"""The example RGB-D frame the README's headline command reads (``examples/frame.npz``).

    python examples/value_chain/make_frame.py runs/value_chain/world -o examples/frame.npz

One dressed view (320 x 240, the benchmark's look) of a scene holding a **test-split** object,
from a camera 0.75 m away at 45 degrees, whose principal point is put at pixel (112, 98) and
which looks at the object's centre, so that ``--click 112,98`` lies on it (checked on the
rendered labels; the next test object is tried otherwise). Written as ``hug.rgbd_frame``
(docs/formats.md), compressed, with the object's click in its header.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import click
import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")
CLICK = (112, 98)
SIZE = (320, 240)


@click.command(context_settings={"help_option_names": ["-h", "--help"]})
@click.argument("world", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("-o", "--output", type=click.Path(path_type=Path), required=True)
def main(world: Path, output: Path) -> None:
    import mujoco
    import trimesh

    from aria2mesh.io.rgbd_frame import write_rgbd_frame
    from aria2mesh.sim.dress import Surroundings, dress
    from aria2mesh.sim.render import SceneRenderer, look_at

    bench = json.loads((world / "bench" / "bench.json").read_text())
    for obj in sorted((o for o in bench["objects"] if o["split"] == "test"), key=lambda o: o["name"]):
        scene_dir = Path(obj["asset"]).parent.parent
        spec = mujoco.MjSpec.from_file(str(scene_dir / "scene.xml"))
        names = dress(spec, scene_dir, Surroundings.sample(scene_dir.name))
        mesh = trimesh.load(Path(obj["asset"]) / "visual.obj", force="mesh")
        mesh.apply_transform(np.array(obj["T_world_object"]))
        target = mesh.bounds.mean(0)
        eye = target + 0.75 * np.array([0.0, -np.cos(np.pi / 4), np.sin(np.pi / 4)])
        f = 0.5 * SIZE[1] / np.tan(np.deg2rad(55.0) / 2)
        K = np.array([[f, 0, CLICK[0]], [0, f, CLICK[1]], [0, 0, 1.0]])
        T = look_at(eye, target)
        renderer = SceneRenderer(spec, *SIZE)
        try:
            frame = renderer.render(K, T)
        finally:
            renderer.close()
        label = names.index(obj["name"]) + 1
        if frame.labels[CLICK[1], CLICK[0]] != label:
            continue
        write_rgbd_frame(
            output,
            frame,
            K,
            T,
            {obj["name"]: list(CLICK)},
            compressed=True,
            scene=scene_dir.name,
            split="test",
            source="examples/value_chain/make_frame.py",
        )
        click.echo(f"{output}: {obj['name']} (test split) under pixel {CLICK}, {output.stat().st_size} bytes")
        return
    raise click.ClickException(f"{world}: no test object lies under pixel {CLICK} in its view")


if __name__ == "__main__":
    main()
