"""Cost of each stage of the final pass's image pipeline (render.sensor, its compression) per 1280x720 frame,
as a ratio to the render: recipes/sensor.yaml rendered at 1280x720 and 16 samples (two frames; Blender's
frame time holds the clean render, the one-sample data layer and the final render), then every stage run on
the rendered linear EXR. Budget (issue 18): the whole pipeline <= 10 % of a 16-sample render.

    .venv/bin/python benchmarks/sensor_cost.py [--frames 8] [--keep DIR]
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(REPO)]

from blendgen.export import sensor as model  # noqa: E402
from blendgen.export.final import jpeg, read_linear  # noqa: E402
from blendgen.export.video import read_video, write_video  # noqa: E402
from blendgen.recipe import load_recipe  # noqa: E402


def best(repeats: int, run) -> float:
    """Wall seconds of the fastest of ``repeats`` runs."""
    times = []
    for _ in range(repeats):
        tic = time.perf_counter()
        run()
        times.append(time.perf_counter() - tic)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=8, help="frames of the video stage")
    parser.add_argument("--keep", type=Path, help="render here (or use the render an earlier run kept there)")
    args = parser.parse_args()
    work = args.keep or Path(tempfile.mkdtemp(prefix="blendgen-sensor-"))
    try:
        log_path = work / "logs" / "render_sensor_0001-0002.log"  # Blender's frame loop
        if not log_path.is_file():  # a render kept by an earlier --keep run is used again
            subprocess.run([sys.executable, "-m", "blendgen", "render", REPO / "recipes" / "sensor.yaml", "-o",
                            work, "--frames", "2", "--resolution", "1280x720", "--samples", "16", "--no-export"],
                           cwd=REPO, capture_output=True, check=True)
        log = log_path.read_text()
        seconds = [float(s) for s in re.findall(r"([0-9.]+) s/frame", log)]
        frame_render = seconds[-1]  # the second frame: persistent data, as in a long sequence
        render_dir = work / "renders" / "sensor"
        sensor = load_recipe(REPO / "recipes" / "sensor.yaml")["render"]["sensor"]
        K = np.array([[640.0, 0, 639.5], [0, 640.0, 359.5], [0, 0, 1]])
        linear = read_linear(render_dir / "left" / "final_0002.exr")
        falloff = model.falloff(sensor["vignetting"], K, 1280, 720)
        rng = np.random.default_rng(0)
        exposed = model.lens(linear, sensor, falloff, K)
        sensed = model.sense(exposed, sensor["noise"], rng)
        image = model.encode(sensed, 8)
        frames = [model.sensor_image(linear, sensor, 0.0, falloff, K, np.random.default_rng(i))
                  for i in range(args.frames)]
        video = work / "bench.mp4"
        stages = {
            "read linear EXR": lambda: read_linear(render_dir / "left" / "final_0002.exr"),
            "lens (cos4 vignetting + chromatic aberration)": lambda: model.lens(linear, sensor, falloff, K),
            "auto-exposure metering": lambda: model.meter(exposed, sensor["exposure"]),
            "bloom (strength 0.2)": lambda: model.bloom(exposed, {"strength": 0.2, "threshold": 1.0, "radius": 0.01}),
            "Poisson-Gaussian noise": lambda: model.sense(exposed, sensor["noise"], rng),
            "white balance": lambda: model.white_balance(sensed, sensor["white_balance"]),
            "sRGB curve, 8 bits": lambda: model.encode(sensed, 8),
            "sRGB curve, 16 bits": lambda: model.encode(sensed, 16),
            "whole sensor model (sensor_image)": lambda: model.sensor_image(linear, sensor, 0.0, falloff, K, rng),
            "JPEG quality 90, encode + decode": lambda: jpeg(image, 90),
        }
        costs = {name: best(3, run) for name, run in stages.items()}
        for codec in ("h264", "h265"):
            costs[f"{codec} crf 28 encode + decode (per frame)"] = best(1, lambda: list(read_video(
                video, None)) if write_video(video, frames, 30, codec, 28) is None else None) / args.frames
        print(f"render of one 1280x720 frame at 16 samples (clean + data + final): {frame_render:.2f} s; "
              f"one 16-sample render ~ half of it")
        for name, cost in costs.items():
            print(f"  {name:<48} {1000 * cost:8.1f} ms   {100 * cost / (frame_render / 2):6.2f} % of a render")
        # auto exposure reads and meters every frame before the frames are written: a second read and lens stage
        pipeline = (2 * costs["read linear EXR"] + costs["lens (cos4 vignetting + chromatic aberration)"]
                    + costs["auto-exposure metering"] + costs["whole sensor model (sensor_image)"]
                    + costs["h264 crf 28 encode + decode (per frame)"])
        print(f"  {'pipeline of recipes/sensor.yaml (read, meter, model, h264)':<48} {1000 * pipeline:8.1f} ms   "
              f"{100 * pipeline / (frame_render / 2):6.2f} % of a render")
    finally:
        if args.keep is None:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
