"""Batch throughput: wall time of a small batch with 1 and 2 local workers and on a local Ray, and what a
resumed run spends on already-finished units; as ratios. With GPUs: throughput per GPU, 1 GPU vs all.

The batch is ``--count`` sequences of the demo's field scene with one or two drones (``--frames``
frames at ``--resolution``, ``--samples`` samples), rendered and exported by ``blendgen batch`` as a user
runs it (a fresh output root per configuration). The resumed run is the same command again on a
finished root: it checks the manifest and every file, renders nothing, and rewrites the dataset-wide
annotations. Target: a resumed run costs < 2 % of the full run.

    .venv/bin/python benchmarks/batch_scaling.py [--count 4] [--frames 6] [--resolution 160x120] [--samples 16]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from blendgen.orchestrate.pools import gpu_count  # noqa: E402


def batch_recipe(folder: Path, frames: int, resolution: list[int], samples: int, device: str) -> Path:
    drone = {"model": {"choice": ["micro_quad", "large_quad"]}, "rpm": {"range": [6000, 9000]},
             "flight": {"points": [[{"range": [-1.5, -0.5]}, 0, 1.5], [{"range": [0.5, 1.5]}, 0.5, 1.7]]}}
    recipe = {
        "name": "bench", "frames": frames, "resolution": resolution,
        "scene": {"kind": "field", "sun_elevation": {"range": [20, 60]}},
        "camera": {"preset": "zed", "position": [0, -5, 1.5], "look_at": [0, 0, 1.5]},
        "drones": [{"name": "a", **drone}, {"name": "b", **drone}],
        "render": {"samples": samples, "device": device},
    }
    path = folder / f"bench_{device}.yaml"
    path.write_text(yaml.safe_dump(recipe, sort_keys=False))
    return path


def timed(args: list[str]) -> float:
    tic = time.perf_counter()
    subprocess.run([sys.executable, "-m", "blendgen", *args], check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    return time.perf_counter() - tic


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=4)
    parser.add_argument("--frames", type=int, default=6)
    parser.add_argument("--resolution", default="160x120")
    parser.add_argument("--samples", type=int, default=16)
    args = parser.parse_args()
    resolution = [int(v) for v in args.resolution.split("x")]
    with tempfile.TemporaryDirectory(prefix="blendgen-batch-") as work:
        work = Path(work)
        recipe = batch_recipe(work, args.frames, resolution, args.samples, "cpu")
        frames = args.count * args.frames

        def batch(out, *extra):
            return timed(["batch", str(recipe), "--count", str(args.count), "-o", str(work / out), *extra])

        one = batch("one", "--workers", "1")
        resumed = batch("one", "--workers", "1")
        two = batch("two", "--workers", "2")
        ray = batch("ray", "--cluster", "ray")
        print(f"{args.count} sequences x {args.frames} frames at {args.resolution}, {args.samples} samples, CPU")
        print(f"  1 worker      {frames / one:6.2f} frames/s   1.00")
        print(f"  2 workers     {frames / two:6.2f} frames/s   {one / two:.2f} x the speed of 1 worker")
        print(f"  Ray (local)   {frames / ray:6.2f} frames/s   {one / ray:.2f} x the speed of 1 local worker")
        print(f"  resumed run on the finished root: {resumed / one:.2%} of the full run (target < 2 %)")
        gpus = gpu_count()
        if gpus:
            recipe = batch_recipe(work, args.frames, resolution, args.samples, "gpu")
            single = batch("gpu1", "--workers", "1")
            every = batch("gpus", "--workers", str(gpus))
            print(f"GPU: 1 GPU {frames / single:.2f} frames/s; {gpus} GPUs {frames / every:.2f} frames/s "
                  f"({frames / every / gpus:.2f} per GPU, scaling {single / every:.2f} x on {gpus})")
    return 0 if resumed / one < 0.02 else 1


if __name__ == "__main__":
    sys.exit(main())
