"""`blendgen stats`: an MPI-Sintel-style statistics report of a dataset, compared with reference datasets."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from blendgen.stats.layout import PASSES, StatsError, scan

__all__ = ["StatsError", "add_arguments", "compute_stats", "main_stats"]

NATURAL_EVERY = 4  # natural-image statistics of every 4th image of a sequence, its first included


class Progress:
    """A plain-text progress bar on stderr, redrawn when the percentage changes (on a terminal) or
    every 10 % (into a log, where each redraw stays)."""

    def __init__(self, total: int, width: int = 30):
        self.total, self.width, self.stream = max(total, 1), width, sys.stderr
        self.done, self.shown = 0, -1
        self.tty = self.stream.isatty()
        self.step = 1 if self.tty else 10

    def __call__(self, n: int) -> None:
        self.done += n
        percent = 100 * self.done // self.total // self.step * self.step
        if percent != self.shown:
            self.shown = percent
            filled = self.width * self.done // self.total
            start, end = ("\r", "") if self.tty else ("", "\n")
            self.stream.write(f"{start}stats [{'#' * filled}{'.' * (self.width - filled)}] {percent:3d}% "
                              f"{self.done}/{self.total} files{end}")
            self.stream.flush()

    def close(self) -> None:
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


def compute_stats(dataset: Path, references: list[Path], pass_name: str = "clean", jobs: int = 1,
                  natural_every: int = NATURAL_EVERY) -> dict:
    """The stats.json document of DATASET and its references (a progress bar on stderr meanwhile); the
    natural-image statistics of every ``natural_every``-th image of each sequence."""
    from blendgen.stats import collect, summary

    if pass_name not in PASSES:
        raise StatsError(f"--pass {pass_name}: unknown image pass (expected one of {', '.join(PASSES)})")
    if jobs < 1:
        raise StatsError(f"--jobs {jobs}: expected a positive number of processes")
    if natural_every < 1:
        raise StatsError(f"--natural-every {natural_every}: expected a positive number of images")
    datasets = [scan(Path(root), pass_name) for root in [dataset, *references]]
    progress = Progress(sum(seq.file_count() for d in datasets for seq in d.sequences))
    try:
        results = collect.collect(datasets, jobs, progress, natural_every)
    finally:
        progress.close()
    return summary.build(datasets, results, pass_name, natural_every)


def main_stats(dataset: Path, references: list[Path], out_dir: Path | None = None,
               pass_name: str = "clean", jobs: int = 1, natural_every: int = NATURAL_EVERY) -> int:
    """Write DATASET's statistics report (compared with each reference) to ``out_dir``
    (default DATASET/stats) and print a summary table; returns 0. Bad input raises StatsError."""
    from blendgen.atomic import file_in_the_way
    from blendgen.stats import report  # matplotlib loads only when a report is written

    out_dir = Path(out_dir) if out_dir is not None else Path(dataset) / "stats"
    blocked = file_in_the_way(out_dir)
    if blocked is not None:  # before the work, not after it
        raise StatsError(f"{out_dir}: expected a folder for the report, but {blocked} is a file")
    doc = compute_stats(dataset, references, pass_name, jobs, natural_every)
    report.write_report(doc, out_dir)
    print(report.terminal_summary(doc))
    for entry in doc["datasets"]:
        for note in entry["notes"]:
            print(f"note ({entry['name']}): {note}")
        for warning in entry["warnings"]:
            print(f"warning ({entry['name']}): {warning['message']}")
    print(f"report: {out_dir / 'report.html'}")
    return 0


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("dataset", type=Path, help="blendgen dataset root (sequences under training/), or any "
                        "layout --reference takes")
    parser.add_argument("--reference", type=Path, action="append", default=[], metavar="PATH",
                        help="reference dataset: a blendgen dataset, an MPI Sintel root, a YOLO set (folder with "
                             "images/ and labels/, or its data.yaml) or a folder of PNG/JPEG images (repeatable)")
    parser.add_argument("-o", "--output", type=Path, default=None, metavar="REPORT_DIR",
                        help="report folder (default DATASET/stats)")
    parser.add_argument("--pass", dest="pass_name", choices=PASSES, default="clean",
                        help="image pass for the image statistics (default clean)")
    parser.add_argument("--jobs", type=int, default=1, metavar="N", help="processes, one sequence each (default 1)")
    parser.add_argument("--natural-every", type=int, default=NATURAL_EVERY, metavar="N",
                        help=f"natural-image statistics of every N-th image of each sequence (default {NATURAL_EVERY})")
