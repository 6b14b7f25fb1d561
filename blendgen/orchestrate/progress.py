"""One progress view over every unit of a run, and the run log.

On a terminal: a live tqdm bar of frames rendered / to render, with the per-frame time, the ETA
(h:m:s), units done and failures; messages print above it. Elsewhere (a pipe, a CI log): one plain line
per step. The run log, ``DIR/logs/run.jsonl``, records every unit's start, end (or failure), host,
device, process id, attempt and seconds, one JSON object per line.
"""

from __future__ import annotations

import datetime
import json
import sys
import time
from pathlib import Path

from tqdm import tqdm

from blendgen.atomic import make_folder


def clock(seconds: float) -> str:
    seconds = int(round(seconds))
    return f"{seconds // 3600}:{seconds // 60 % 60:02d}:{seconds % 60:02d}"


class Progress:
    def __init__(self, frames: int, units: int, stream=None):
        self.stream = stream or sys.stderr
        self.frames, self.units = frames, units
        self.frames_done = self.units_done = self.failed = 0
        self.recent: list[float] = []  # seconds of the last frames rendered
        self.started = time.monotonic()
        self.bar = tqdm(total=frames, unit="frame", file=self.stream, dynamic_ncols=True,
                        bar_format="{l_bar}{bar}| {n_fmt}/{total_fmt} frames [{elapsed}<{remaining}]{postfix}") \
            if self.stream.isatty() else None
        self._postfix()

    def _per_frame(self) -> float | None:
        return sum(self.recent) / len(self.recent) if self.recent else None

    def _postfix(self):
        if self.bar is not None:
            per = self._per_frame()
            self.bar.set_postfix_str(f"{per:.2f} s/frame, units {self.units_done}/{self.units}, "
                                     f"{self.failed} failed" if per else f"units {self.units_done}/{self.units}")

    def message(self, text: str) -> None:
        if self.bar is not None:
            self.bar.write(text, file=self.stream)
        else:
            print(text, file=self.stream, flush=True)

    def frame(self, unit, frame: int, seconds: float) -> None:
        self.frames_done += 1
        self.recent = (self.recent + [seconds])[-20:]
        if self.bar is not None:
            self.bar.update(1)
            self._postfix()
            return
        elapsed = time.monotonic() - self.started
        eta = elapsed / self.frames_done * (self.frames - self.frames_done)
        self.message(f"{self.frames_done}/{self.frames} frames  {unit.name}: frame {frame}  "
                     f"{seconds:.2f} s/frame  ETA {clock(eta)}")

    def unit_finished(self, unit, ok: bool) -> None:
        self.units_done += ok
        self.failed += not ok
        self._postfix()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


class RunLog:
    """Appends events to ``DIR/logs/run.jsonl``."""

    def __init__(self, root: Path):
        self.path = Path(root) / "logs" / "run.jsonl"

    def write(self, unit, event: str, **data) -> None:
        make_folder(self.path.parent)
        now = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="milliseconds")
        with open(self.path, "a", encoding="utf-8") as handle:
            handle.write(json.dumps({"time": now, "unit": unit.name, "event": event, **data}) + "\n")
