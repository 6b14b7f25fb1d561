"""Export speed on a synthetic 1280x720 stereo sequence: export time per stereo frame against the
time to only read that frame's EXRs (left + right), with and without stereo matching (SGBM + WLS).

    .venv/bin/python benchmarks/export_speed.py [--frames 4] [--keep DIR]
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(REPO), str(REPO / "tests")]

import synthetic as syn  # noqa: E402

from blendgen.exr import read_passes  # noqa: E402
from blendgen.export import export_sequence  # noqa: E402


def scene(frames: int) -> syn.Setup:
    """ZED-like stereo camera panning over a ground plane under open sky, two drones crossing."""
    return syn.Setup(
        width=1280, height=720, focal=700.0, baseline=0.12,
        cameras=[syn.camera_pose(position=(0.0, 0.2 * k, 1.5), yaw=0.004 * k) for k in range(frames)],
        scenery=[((0.0, 60.0, -0.5), (80.0, 60.0, 0.5))],  # ground, top face at z = 0
        drones=[syn.Drone(1, (0.12, 0.1, 0.05), [(-1.0 + 0.1 * k, 4.0, 1.6) for k in range(frames)], name="alpha"),
                syn.Drone(2, (0.3, 0.25, 0.1), [(2.0, 12.0 - 0.3 * k, 2.5) for k in range(frames)], name="bravo")],
        vector=lambda k, index, depth: np.where((depth < 1e9)[..., None], np.float32([0.4, -0.2, -0.5, 0.3]), 0),
    )


def best_of(repeats: int, run) -> tuple[float, float]:
    """(wall, CPU) seconds of the fastest of ``repeats`` runs; CPU counts every thread."""
    times = []
    for _ in range(repeats):
        wall, cpu = time.perf_counter(), time.process_time()
        run()
        times.append((time.perf_counter() - wall, time.process_time() - cpu))
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=4)
    parser.add_argument("--keep", type=Path, help="build and export here instead of a temporary folder")
    args = parser.parse_args()
    work = args.keep or Path(tempfile.mkdtemp(prefix="blendgen-bench-"))
    try:
        render = syn.build(work, "bench", scene(args.frames))
        n = args.frames
        exrs = [render / view / f"frame_{f:04d}.exr" for f in range(1, n + 1) for view in ("left", "right")]
        read = np.array(best_of(3, lambda: [read_passes(p) for p in exrs])) / n
        read_left = np.array(best_of(3, lambda: [read_passes(p) for p in exrs[::2]])) / n
        rows = []
        for label, outputs in (("export, no stereo matching", {"stereo_matching": False}),
                               ("export, all outputs", {})):
            run = best_of(2, lambda: export_sequence(render, work, outputs=outputs, log=lambda _: None))
            rows.append((label, np.array(run) / n))
        print(f"1280x720 stereo, {n} frames, {len(os.sched_getaffinity(0))} cores; seconds per stereo frame")
        print(f"{'':29}{'wall':>7} {'CPU':>7}   wall / read wall")
        print(f"  {'read left + right EXRs':<27}{read[0]:7.3f} {read[1]:7.3f}   (left only: {read_left[0]:.3f})")
        for label, (wall, cpu) in rows:
            print(f"  {label:<27}{wall:7.3f} {cpu:7.3f}   {wall / read[0]:5.2f}")
        matching = rows[1][1] - rows[0][1]
        print(f"  {'stereo matching alone':<27}{matching[0]:7.3f} {matching[1]:7.3f}")
    finally:
        if args.keep is None:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
