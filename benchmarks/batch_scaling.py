"""Batch throughput: wall time of a small batch with 1 and 2 local workers and on a local Ray, and what a
resumed run spends on already-finished units; as ratios. With GPUs: throughput per GPU, 1 GPU vs all.

The batch is ``--count`` sequences of the demo's field scene with two drones (``--frames`` frames at
``--resolution``, ``--samples`` samples), rendered and exported by ``blendgen batch`` as a user runs it
(a fresh output root per configuration). The resumed run is the same command again on a finished root:
it checks the manifest and every file, renders nothing, and rewrites the dataset-wide annotations.
Target: a resumed run costs < 2 % of the full run.

One long sequence (``--long`` frames at ``--long-resolution``, one worker): the resume after a SIGKILL at
90 % of its frames, as a share of the whole run (target <= 15 % for 20 frames: it renders and exports the
frames left, and makes the sequence's own files again); and its speed-up on several workers (one per GPU,
or 2 on the CPU), which cut it in pieces. Its frames are larger than the batch's, about 11 s each on
a 2-core CPU, as users' long sequences have (many seconds a frame): at 160x120 a frame takes about 1.3 s,
and the fixed seconds of any run (a Blender's start, the scene's build and its first render) cost as much
as the 2 frames left. Last, the manifest of a 100000-frame batch (a render and an export line a frame):
its size and how long it takes to read.

    .venv/bin/python benchmarks/batch_scaling.py [--count 4] [--frames 6] [--long 20] [--resolution 160x120]
        [--long-resolution 480x360] [--samples 16]
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from blendgen.cli import resolution_option  # noqa: E402
from blendgen.orchestrate.manifest import Manifest  # noqa: E402
from blendgen.orchestrate.pools import gpu_count  # noqa: E402


def batch_recipe(folder: Path, frames: int, resolution: list[int], samples: int, device: str) -> Path:
    """The benchmark's recipe (the demo's field scene, two drones), written to ``folder``."""
    drone = {"model": {"choice": ["micro_quad", "large_quad"]}, "rpm": {"range": [6000, 9000]},
             "flight": {"points": [[{"range": [-1.5, -0.5]}, 0, 1.5], [{"range": [0.5, 1.5]}, 0.5, 1.7]]}}
    recipe = {
        "name": "bench", "frames": frames, "resolution": resolution,
        "scene": {"kind": "field", "sun_elevation": {"range": [20, 60]}},
        "camera": {"preset": "zed", "position": [0, -5, 1.5], "look_at": [0, 0, 1.5]},
        "drones": [{"name": "a", **drone}, {"name": "b", **drone}],
        "render": {"samples": samples, "device": device},
    }
    path = folder / f"bench_{device}_{resolution[0]}x{resolution[1]}.yaml"
    path.write_text(yaml.safe_dump(recipe, sort_keys=False))
    return path


def timed(args: list[str]) -> float:
    tic = time.perf_counter()
    subprocess.run([sys.executable, "-m", "blendgen", *args], check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    return time.perf_counter() - tic


def killed_after(args: list[str], frames: int) -> None:
    """Run blendgen and SIGKILL it once it has reported ``frames`` rendered frames."""
    process = subprocess.Popen([sys.executable, "-m", "blendgen", *args], stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, text=True)
    seen = 0
    for line in process.stderr:
        seen += bool(re.match(r"render \S+ \d+-\d+: frame \d+ in ", line))
        if seen >= frames:
            process.kill()
            break
    process.wait()
    time.sleep(1)  # its workers die with it


def manifest_cost(folder: Path, model: Path, frames: int = 100_000) -> tuple[float, float]:
    """(MB, seconds to load) of the manifest of ``frames`` stereo frames (1000 sequences), each frame with a
    render and an export line like those of frame 2 of the finished root ``model``."""
    folder.mkdir()
    lines = [json.loads(line) for line in (model / "manifest.jsonl").read_text().splitlines()]
    like = [next(e for e in lines if e["kind"] == kind and e.get("frame") == 2) for kind in ("frame", "export")]
    with open(folder / "manifest.jsonl", "w") as handle:
        for k in range(frames):
            name, frame = f"bench_{k // 100:03d}", k % 100 + 1
            for entry in like:
                text = json.dumps({**entry, "sequence": name, "frame": frame})
                handle.write(text.replace(f"/{entry['sequence']}/", f"/{name}/").replace("_0002.", f"_{frame:04d}.")
                             + "\n")
    tic = time.perf_counter()
    Manifest.load(folder)
    return (folder / "manifest.jsonl").stat().st_size / 1e6, time.perf_counter() - tic


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=4)
    parser.add_argument("--frames", type=int, default=6)
    parser.add_argument("--long", type=int, default=20, help="frames of the long sequence")
    parser.add_argument("--resolution", type=resolution_option, default="160x120")
    parser.add_argument("--long-resolution", type=resolution_option, default="480x360",
                        help="the long sequence's frames")
    parser.add_argument("--samples", type=int, default=16)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="blendgen-batch-") as work:
        work = Path(work)
        recipe = batch_recipe(work, args.frames, args.resolution, args.samples, "cpu")
        frames = args.count * args.frames

        def batch(out, *extra):
            return timed(["batch", str(recipe), "--count", str(args.count), "-o", str(work / out), *extra])

        one = batch("one", "--workers", "1")
        resumed = batch("one", "--workers", "1")
        two = batch("two", "--workers", "2")
        ray = batch("ray", "--cluster", "ray")
        width, height = args.resolution
        print(f"{args.count} sequences x {args.frames} frames at {width}x{height}, {args.samples} samples, CPU")
        print(f"  1 worker      {frames / one:6.2f} frames/s   1.00")
        print(f"  2 workers     {frames / two:6.2f} frames/s   {one / two:.2f} x the speed of 1 worker")
        print(f"  Ray (local)   {frames / ray:6.2f} frames/s   {one / ray:.2f} x the speed of 1 local worker")
        print(f"  resumed run on the finished root: {resumed / one:.2%} of the full run (target < 2 %)")

        def long(recipe, out, *extra):
            return ["batch", str(recipe), "--count", "1", "--frames", str(args.long), "-o", str(work / out), *extra]

        long_recipe = batch_recipe(work, args.frames, args.long_resolution, args.samples, "cpu")
        whole = timed(long(long_recipe, "long", "--workers", "1"))
        killed_after(long(long_recipe, "killed", "--workers", "1"), round(0.9 * args.long))
        resume = timed(long(long_recipe, "killed", "--workers", "1"))
        spread = timed(long(long_recipe, "spread", "--workers", "2"))
        width, height = args.long_resolution
        print(f"1 sequence x {args.long} frames at {width}x{height}, 1 worker: {args.long / whole:.2f} frames/s;"
              f" the resume after a kill at 90 % costs {resume / whole:.1%} of the whole run "
              f"(target <= 15 %); on 2 workers {whole / spread:.2f} x the speed of 1")
        size, seconds = manifest_cost(work / "manifest", work / "long")
        print(f"manifest of 100000 stereo frames (rendered and exported): {size:.0f} MB, read in {seconds:.2f} s")
        gpus = gpu_count()
        if gpus:
            recipe = batch_recipe(work, args.frames, args.resolution, args.samples, "gpu")
            single = batch("gpu1", "--workers", "1")
            every = batch("gpus", "--workers", str(gpus))
            print(f"GPU: 1 GPU {frames / single:.2f} frames/s; {gpus} GPUs {frames / every:.2f} frames/s "
                  f"({frames / every / gpus:.2f} per GPU, scaling {single / every:.2f} x on {gpus})")
            long_recipe = batch_recipe(work, args.frames, args.long_resolution, args.samples, "gpu")
            single = timed(long(long_recipe, "gpu_long1", "--workers", "1"))
            every = timed(long(long_recipe, "gpu_long", "--workers", str(gpus)))
            print(f"GPU: 1 sequence x {args.long} frames on {gpus} GPUs: {single / every:.2f} x the speed of 1 GPU")
    return 0 if resumed / one < 0.02 and resume / whole <= 0.15 else 1


if __name__ == "__main__":
    sys.exit(main())
