"""What each built-in landscape costs against ``field_noon``: render seconds per frame (beauty + data layer,
as the product renders them) and peak memory, at 640x512 and 16 samples.

Each scene is built and rendered in a fresh Blender (a subprocess, so its peak resident memory is its
own): ``recipes/landscape.yaml`` with the scene swapped, a one-sample warm-up render (scene sync, BVH), then
``--frames`` timed frames. Scenes take turns with ``field_noon`` back to back (field, A, field, B, ...)
and each is compared with the field run next to it, so the load of a shared machine hits both alike.
Budget: <= 2x field_noon's time per frame and <= 4 GB; the script exits 1 when a scene misses it.

    .venv/bin/python benchmarks/scene_cost.py [--resolution 640x512] [--samples 16] [--frames 2]
                                              [--look-at X Y Z] [scenes/treeline_spring.yaml ...]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

BASELINE = REPO / "scenes" / "field_noon.yaml"
BUDGET_TIME, BUDGET_GB = 2.0, 4.0


def measure(scene: str, resolution: str, samples: int, frames: int, look_at: list | None) -> dict:
    """Runs in the child: build and render; prints one JSON line."""
    import resource
    import tempfile
    import time

    from blendgen.blender import render
    from blendgen.blender.run import build_scene
    from blendgen.recipe import resolve_recipe
    from blendgen.recipe.yamlio import load_yaml

    width, height = (int(v) for v in resolution.split("x"))
    example = REPO / "recipes" / "landscape.yaml"
    data, _ = load_yaml(str(example))
    data["scene"] = str(Path(scene).resolve())
    if look_at is not None:
        data["camera"]["look_at"] = look_at
    recipe = resolve_recipe(data, example, {}, {"resolution": [width, height], "samples": samples})
    with tempfile.TemporaryDirectory(prefix="blendgen-scene-cost-") as work:
        tic = time.perf_counter()
        scene_, views, _ = build_scene(recipe, Path(work))
        built = time.perf_counter() - tic
        scene_.camera = views["left"]
        layers = [render.BEAUTY, render.DATA]
        scene_.cycles.samples = 1
        render.render_layers(scene_, layers)  # warm-up: scene sync, BVH, kernels
        scene_.cycles.samples = samples
        times = []
        for frame in range(1, frames + 1):
            scene_.frame_set(frame)
            tic = time.perf_counter()
            render.render_layers(scene_, layers)
            times.append(time.perf_counter() - tic)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20  # kB -> GB
    return {"build_s": built, "frame_s": statistics.median(times), "peak_gb": peak}


def run(scene: Path, args) -> dict:
    result = subprocess.run([sys.executable, __file__, "--child", str(scene), "--resolution", args.resolution,
                             "--samples", str(args.samples), "--frames", str(args.frames),
                             *(["--look-at", *map(str, args.look_at)] if args.look_at else [])],
                            capture_output=True, text=True, check=True)
    return json.loads(result.stdout.strip().splitlines()[-1])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="*", type=Path)
    parser.add_argument("--resolution", default="640x512")
    parser.add_argument("--samples", type=int, default=16)
    parser.add_argument("--frames", type=int, default=2)
    parser.add_argument("--look-at", type=float, nargs=3, metavar=("X", "Y", "Z"),
                        help="where the camera (1.6 m up) looks, for every scene and field_noon alike; default the "
                             "recipe's tree line 110 m off, 14 m up (field_noon's frame is then 70 %% sky)")
    parser.add_argument("--child", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        print(json.dumps(measure(args.child, args.resolution, args.samples, args.frames, args.look_at)))
        return 0
    scenes = args.scenes or sorted(p for p in (REPO / "scenes").glob("*.yaml") if "kind: landscape" in p.read_text())
    print(f"{args.resolution}, {args.samples} samples, {args.frames} frames each, against field_noon run just before")
    failed = False
    for scene in scenes:
        field, cost = run(BASELINE, args), run(scene, args)
        ratio = cost["frame_s"] / field["frame_s"]
        ok = ratio <= BUDGET_TIME and cost["peak_gb"] <= BUDGET_GB
        failed |= not ok
        print(f"{scene.stem:18s} {ratio:5.2f} x field_noon per frame ({cost['frame_s']:.2f} s vs "
              f"{field['frame_s']:.2f} s), peak {cost['peak_gb']:.2f} GB "
              f"(field_noon {field['peak_gb']:.2f} GB), build {cost['build_s']:.1f} s vs {field['build_s']:.1f} s"
              f"  {'ok' if ok else 'OVER BUDGET'}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
