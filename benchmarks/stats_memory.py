"""Benchmark `blendgen stats` collection: frames per second and peak memory for 100 and 1000 frames.

Each size runs in its own subprocess on a synthetic one-sequence dataset at 1024x436 (Sintel's size):
flow, clean image, depth, instance mask per frame, plus drone labels and render metadata. Frames are
hard links to a few generated variants, so 1000 frames cost little disk while every frame is still read
and accumulated through the real readers. Peak memory is tracemalloc's peak (every NumPy buffer is
traced) during collection, and ru_maxrss of the subprocess. Streaming means the peak for 1000 frames is
within 10% of the peak for 100 frames; the script exits 1 otherwise.

    .venv/bin/python benchmarks/stats_memory.py [--sizes 100 1000] [--jobs 1]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

from blendgen.formats.dpt import write_dpt
from blendgen.formats.flo import write_flo
from blendgen.formats.masks import write_mask16, write_png_rgb

WIDTH, HEIGHT = 1024, 436
VARIANTS = 4
TOLERANCE = 0.10


def _variant_files(folder: Path, k: int, width: int = WIDTH, height: int = HEIGHT) -> dict[str, Path]:
    """Frame files of variant k: a smooth flow field with a fast drone and an unknown patch, etc."""
    rng = np.random.default_rng(k)
    y, x = np.mgrid[0:height, 0:width].astype(np.float32)
    drone = (np.abs(x - 300 - 80 * k) < 20) & (np.abs(y - 200) < 12)
    flow = np.dstack([6 * np.cos(x / 90 + k) + 0.02 * (y - 218), 3 * np.sin(y / 60 - k)])
    flow[drone] = (25.0, -8.0)
    invalid = (x < 30) & (y < 30)
    rgb = np.clip(np.dstack([x / 4, y / 2, (x + y) / 6]) + rng.normal(0, 12, (height, width, 3)), 0, 255)
    depth = np.where(y < 120, np.inf, 3.0 + (y - 120) / 20).astype(np.float32)
    depth[drone] = 4.0 + k
    files = {kind: folder / f"{kind}_{k}{suffix}" for kind, suffix in
             (("flow", ".flo"), ("image", ".png"), ("depth", ".dpt"), ("mask", ".png"))}
    write_flo(files["flow"], flow, invalid)
    write_png_rgb(files["image"], rgb.astype(np.uint8))
    write_dpt(files["depth"], depth)
    write_mask16(files["mask"], drone.astype(np.uint16))
    return files


def make_dataset(root: Path, frames: int, sequences: tuple[str, ...] = ("seq",), width: int = WIDTH,
                 height: int = HEIGHT) -> Path:
    """``frames`` frames in each of ``sequences`` (hard links to VARIANTS generated frames), labels and
    render metadata."""
    variants = [_variant_files(root / "variants", k, width, height) for k in range(VARIANTS)]
    for seq in sequences:
        _sequence(root, seq, frames, variants, width, height)
    return root


def _sequence(root: Path, seq: str, frames: int, variants: list[dict[str, Path]], width: int, height: int) -> None:
    folders = {"flow": f"training/flow/{seq}", "image": f"training/clean/{seq}", "depth": f"training/depth/{seq}",
               "mask": f"training/instance_masks/{seq}"}
    for kind, folder in folders.items():
        (root / folder).mkdir(parents=True)
    for f in range(1, frames + 1):
        files = variants[f % VARIANTS]
        for kind, folder in folders.items():
            if kind != "flow" or f < frames:
                os.link(files[kind], root / folder / f"frame_{f:04d}{files[kind].suffix}")
    records = [{"frame": f, "id": i, "name": f"drone{i}", "visible_pixels": 900 * i, "box": [300, 190, 40, 24],
                "amodal_box": [300, 190, 40, 24], "truncation": 0.0, "occlusion": 0.1, "position": [0.1, 0.0, 4.0],
                "distance": 4.0, "azimuth": 1.0, "elevation": 0.0, "velocity": [0.0, 0.0, 1.0],
                "relative_speed": 1.0} for f in range(1, frames + 1) for i in (1, 2)]
    (root / "training" / "objects").mkdir(exist_ok=True)
    labels = {"sequence": seq, "width": width, "height": height, "fps": 24, "frame_count": frames,
              "objects": records}
    (root / "training" / "objects" / f"{seq}.json").write_text(json.dumps(labels))
    (root / "renders" / seq).mkdir(parents=True)
    (root / "renders" / seq / "metadata.json").write_text(json.dumps({"scene": "synthetic"}))


def measure(frames: int, jobs: int) -> dict:
    """Collect one synthetic dataset in this process (the subprocess side)."""
    from blendgen.stats import compute_stats

    with tempfile.TemporaryDirectory() as tmp:
        dataset = make_dataset(Path(tmp) / "ds", frames)
        tracemalloc.start()
        start = time.perf_counter()
        doc = compute_stats(dataset, [], jobs=jobs)
        seconds = time.perf_counter() - start
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
    assert doc["datasets"][0]["summary"]["frames"] == frames
    return {"frames": frames, "seconds": seconds, "fps": frames / seconds, "peak_traced_mib": peak / 2**20,
            "max_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[100, 1000])
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--child", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        print(json.dumps(measure(args.child, args.jobs)))
        return 0
    rows = []
    for frames in args.sizes:
        out = subprocess.run([sys.executable, __file__, "--child", str(frames), "--jobs", str(args.jobs)],
                             check=True, capture_output=True, text=True).stdout
        rows.append(json.loads(out.splitlines()[-1]))
    print(f"{'frames':>7} {'seconds':>9} {'frames/s':>9} {'peak traced MiB':>16} {'max RSS MiB':>12}")
    for r in rows:
        print(f"{r['frames']:>7} {r['seconds']:>9.1f} {r['fps']:>9.2f} {r['peak_traced_mib']:>16.1f} "
              f"{r['max_rss_mib']:>12.1f}")
    ratio = rows[-1]["peak_traced_mib"] / rows[0]["peak_traced_mib"]
    print(f"peak memory ratio {rows[-1]['frames']} / {rows[0]['frames']} frames: {ratio:.3f} "
          f"(streaming: at most {1 + TOLERANCE:.2f})")
    return 0 if ratio <= 1 + TOLERANCE else 1


if __name__ == "__main__":
    raise SystemExit(main())
