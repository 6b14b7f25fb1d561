"""What the point-sampled ground truth costs at render time: Cycles render time per frame with the data
layer and with super-resolved data passes, as ratios to rendering the beauty layer alone.

The demo recipe's scene (field, sun and sky, three drones, ZED-like camera; left view) is built once
with the real bpy; each configuration then renders the same frames through the render calls the
product makes (``blendgen.blender.render.render_layers``):

    beauty         the beauty layer alone (the baseline: what rendering costs without ground truth)
    data           beauty + data layer in one call (the default, supersample 1)
    supersample 2  beauty + data layer, then the data layer at 2x (even k: both resolutions)
    supersample 3  beauty alone, then the data layer at 3x (odd k: its central sub-pixels)

at 16 and 64 beauty samples. The figures are ratios of the median time per render (never absolute
times, which depend on the machine); the configurations take turns on each frame. Targets: data <=
1.10 at 16 samples, supersample 2 <= 1.40; the script exits 1 when one is missed.

    .venv/bin/python benchmarks/ground_truth_cost.py [--resolution 320x240] [--frames 3] [--rounds 3]
                                                     [--samples 16 64]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from blendgen.recipe import load_recipe  # noqa: E402

CONFIGS = {
    "beauty": [("beauty", 1)],
    "data": [("beauty+data", 1)],
    "supersample 2": [("beauty+data", 1), ("data", 2)],
    "supersample 3": [("beauty", 1), ("data", 3)],
}
TARGETS = {("data", 16): 1.10, ("supersample 2", 16): 1.40}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolution", default="320x240")
    parser.add_argument("--frames", type=int, default=3)
    parser.add_argument("--rounds", type=int, default=3, help="repetitions of every frame and configuration")
    parser.add_argument("--samples", type=int, nargs="+", default=[16, 64])
    args = parser.parse_args()
    width, height = (int(v) for v in args.resolution.split("x"))
    recipe = load_recipe(REPO / "recipes" / "demo.yaml", {"resolution": [width, height]})

    from blendgen.blender import render
    from blendgen.blender.run import build_scene

    with tempfile.TemporaryDirectory(prefix="blendgen-gt-cost-") as work:
        scene, views, _ = build_scene(recipe, Path(work))
        scene.camera = views["left"]
        layers = {"beauty": [render.BEAUTY], "data": [render.DATA], "beauty+data": [render.BEAUTY, render.DATA]}
        render.render_layers(scene, [render.BEAUTY])  # warm-up: scene sync, kernels, BVH
        print(f"demo scene, {width}x{height}, left view, {args.frames} frames x {args.rounds} rounds, "
              f"on the {render.device_name(scene)}")
        failed = False
        for samples in args.samples:
            scene.cycles.samples = samples
            times = {name: [] for name in CONFIGS}
            for _ in range(args.rounds):  # configurations interleaved frame by frame: drift hits all alike
                for frame in range(1, args.frames + 1):
                    scene.frame_set(frame)
                    for name, calls in CONFIGS.items():
                        tic = time.perf_counter()
                        for which, scale in calls:
                            render.render_layers(scene, layers[which], scale=scale)
                        times[name].append(time.perf_counter() - tic)
            medians = {name: statistics.median(t) for name, t in times.items()}
            for name, seconds in medians.items():
                ratio = seconds / medians["beauty"]
                target = TARGETS.get((name, samples))
                verdict = "" if target is None else \
                    f"  (target <= {target:.2f}: {'ok' if ratio <= target else 'MISSED'})"
                failed |= target is not None and ratio > target
                print(f"{samples:3d} samples  {name:14s} {ratio:5.2f} x beauty{verdict}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
