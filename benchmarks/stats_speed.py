"""Benchmark a whole `blendgen stats` run: where its time goes, as shares of the run.

A synthetic dataset at 640x512 (the real footage's size) of SEQUENCES sequences of FRAMES frames each
(flow, clean image, depth, instance mask per frame, labels and render metadata; frames are hard links to
a few generated noisy variants, see stats_memory.py) is reported with --jobs 1, timing: the statistics
(compute_stats), the natural-image statistics within them (NaturalStatistics.add), the plots, the data
gallery (reading its frames and encoding its tiles) and the page. The issue's target: the gallery at most
10 % of a run; the script exits 1 above it.

    .venv/bin/python benchmarks/stats_speed.py [--sequences 10] [--frames 14]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from stats_memory import make_dataset  # noqa: E402  (benchmarks/ is no package)

WIDTH, HEIGHT = 640, 512
GALLERY_TARGET = 0.10


def _timed(target, name: str, seconds: dict, key: str):
    """``target.name`` wrapped to add its run time to ``seconds[key]``."""
    inner = getattr(target, name)

    def wrapper(*args, **kwargs):
        start = time.perf_counter()
        try:
            return inner(*args, **kwargs)
        finally:
            seconds[key] = seconds.get(key, 0.0) + time.perf_counter() - start

    setattr(target, name, wrapper)


def measure(sequences: int, frames: int) -> dict:
    from blendgen.stats import compute_stats, gallery, page, plots, report

    seconds: dict[str, float] = {"natural": 0.0}
    try:
        from blendgen.stats.natural import NaturalStatistics
        _timed(NaturalStatistics, "add", seconds, "natural")
    except ImportError:  # a blendgen before the natural-image statistics, for a baseline
        pass
    with tempfile.TemporaryDirectory() as tmp:
        names = tuple(f"seq{i:02d}" for i in range(sequences))
        dataset = make_dataset(Path(tmp) / "ds", frames, names, WIDTH, HEIGHT)
        out = Path(tmp) / "report"
        start = time.perf_counter()
        doc = compute_stats(dataset, [], jobs=1)
        seconds["statistics"] = time.perf_counter() - start
        for module, name, key in ((plots, "render", "plots"), (gallery, "write_gallery", "gallery"),
                                  (page, "render", "page")):
            _timed(module, name, seconds, key)
        start = time.perf_counter()
        report.write_report(doc, out)
        seconds["report"] = time.perf_counter() - start
        tiles = sum(1 for p in (out / "gallery").rglob("*") if p.is_file())
        size = sum(p.stat().st_size for p in (out / "gallery").rglob("*") if p.is_file())
    total = seconds["statistics"] + seconds["report"]
    return {"sequences": sequences, "frames": sequences * frames, "seconds": total,
            "statistics_s": seconds["statistics"], "natural_s": seconds["natural"], "plots_s": seconds["plots"],
            "gallery_s": seconds["gallery"], "gallery_files": tiles, "gallery_mib": size / 2**20,
            **{f"{part}_share": seconds[part] / total for part in ("natural", "plots", "gallery")}}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sequences", type=int, default=10)
    parser.add_argument("--frames", type=int, default=14, help="frames per sequence")
    args = parser.parse_args()
    r = measure(args.sequences, args.frames)
    print(json.dumps(r))
    print(f"{r['frames']} frames in {r['sequences']} sequences at {WIDTH}x{HEIGHT}: {r['seconds']:.1f} s "
          f"({r['frames'] / r['statistics_s']:.1f} frames/s of statistics)")
    for part in ("natural", "plots", "gallery"):
        print(f"  {part:8} {r[part + '_s']:6.1f} s  share {r[part + '_share']:.3f}")
    print(f"  gallery: {r['gallery_files']} files, {r['gallery_mib']:.1f} MiB, "
          f"{1000 * r['gallery_s'] / r['gallery_files']:.0f} ms each (reading its frames included)")
    print(f"gallery share {r['gallery_share']:.3f} (target: at most {GALLERY_TARGET:.2f})")
    return 0 if r["gallery_share"] <= GALLERY_TARGET else 1


if __name__ == "__main__":
    raise SystemExit(main())
