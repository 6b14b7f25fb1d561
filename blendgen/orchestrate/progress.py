"""One progress view over every unit of a run, and the run log.

Progress counts frames: each frame a render unit renders and each frame an export unit exports, as the
workers report them. On a terminal: a live tqdm bar with frames rendered and exported, seconds per
frame, units done and failed, and the ETA (h:m:s); messages print above it. Elsewhere (a pipe, a CI
log): one plain line per frame with the same figures. The run log, ``DIR/logs/run.jsonl``, records
every unit's start, end (or failure), host, device, process id, attempt and seconds, one JSON object
per line.
"""

from __future__ import annotations

import datetime
import json
import sys
import time
from collections import Counter
from pathlib import Path

from tqdm import tqdm

from blendgen.atomic import make_folder

DONE = {"render": "rendered", "export": "exported"}


def clock(seconds: float) -> str:
    seconds = int(round(seconds))
    return f"{seconds // 3600}:{seconds // 60 % 60:02d}:{seconds % 60:02d}"


class Progress:
    """``work``: the frames of each unit to run (a Unit: kind, name). A unit is done when all its frames
    are; ``fail`` takes back what a unit had counted (a retried unit keeps its frames: they are recorded
    and not made again)."""

    def __init__(self, work: dict, stream=None):
        self.stream = stream or sys.stderr
        self.work = dict(work)
        self.counted = dict.fromkeys(self.work, 0)
        # running sums, kept in step by _count, so that each event costs the same however many units run
        self.total, self.done = Counter(), Counter()  # frames per kind: to run, and counted
        for unit, frames in self.work.items():
            self.total[unit.kind] += frames
        self.finished = sum(frames == 0 for frames in self.work.values())  # units whose frames all counted
        self.failed = 0
        self.recent = {kind: [] for kind in DONE}  # seconds of the last frames of each kind
        self.started = time.monotonic()
        self.bar = tqdm(total=self._total(), desc=self.summary(), file=self.stream, dynamic_ncols=True,
                        mininterval=0.1, bar_format="{percentage:3.0f}%|{bar}| {desc}") \
            if self.work and self.stream.isatty() else None

    def _total(self, kind=None) -> int:
        return self.total[kind] if kind else sum(self.total.values())

    def _done(self, kind=None) -> int:
        return self.done[kind] if kind else sum(self.done.values())

    def _count(self, unit, frames: int) -> None:
        """Set the unit's counted frames, and the sums with them."""
        before = self.counted[unit]
        self.done[unit.kind] += frames - before
        self.finished += (frames == self.work[unit]) - (before == self.work[unit])
        self.counted[unit] = frames

    def _per_frame(self, kind) -> float | None:
        recent = self.recent[kind]
        return sum(recent) / len(recent) if recent else None

    def eta(self) -> float | None:
        """Seconds left: the time so far, scaled by the work left over the work done, each frame weighed
        by its kind's recent seconds per frame (a rendered frame costs more than an exported one; until a
        kind has frames, as much as the other kind's)."""
        known = [t for t in map(self._per_frame, DONE) if t is not None]
        per = {kind: self._per_frame(kind) or (known[0] if known else 0.0) for kind in DONE}
        done = sum(self._done(kind) * per[kind] for kind in DONE)
        left = sum((self._total(kind) - self._done(kind)) * per[kind] for kind in DONE)
        return (time.monotonic() - self.started) * left / done if done else None

    def summary(self) -> str:
        """e.g. ``rendered 12/24 (1.93 s/frame), exported 3/24 (0.31 s/frame), units 1/2, ETA 0:00:41``"""
        parts = []
        for kind, verb in DONE.items():
            if self._total(kind):
                per = self._per_frame(kind)
                timed = f" ({per:.2f} s/frame)" if per else ""
                parts.append(f"{verb} {self._done(kind)}/{self._total(kind)}{timed}")
        parts.append(f"units {self.finished}/{len(self.work)}" + (f", {self.failed} failed" if self.failed else ""))
        eta = self.eta()
        parts.append(f"ETA {clock(eta) if eta is not None else '-:--:--'}")
        return ", ".join(parts)

    def _show(self):
        if self.bar is not None:
            self.bar.total, self.bar.n = self._total(), self._done()
            self.bar.set_description_str(self.summary())  # redraws

    def message(self, text: str) -> None:
        if self.bar is not None:
            self.bar.write(text, file=self.stream)
        else:
            print(text, file=self.stream, flush=True)

    def frame(self, unit, frame: int, seconds: float) -> None:
        self._count(unit, self.counted[unit] + 1)
        self.recent[unit.kind] = (self.recent[unit.kind] + [seconds])[-20:]
        if self.bar is not None:
            self._show()
        else:
            self.message(f"{unit.name}: frame {frame} in {seconds:.2f} s; {self.summary()}")

    def move(self, source, target, frames: int) -> None:
        """``frames`` of ``source``'s work become ``target``'s (a unit new to the view, or one it has): an export
        ahead of the renders takes frames on from its sequence's export, and gives back those it did not do."""
        for unit, change in ((source, -frames), (target, frames)):
            before = self.counted.setdefault(unit, 0) == self.work.get(unit)
            self.work[unit] = self.work.get(unit, 0) + change
            self.finished += (self.counted[unit] == self.work[unit]) - before
        self._show()

    def fail(self, unit) -> None:
        """The unit failed for good: its frames leave the count."""
        self._count(unit, 0)
        self.total[unit.kind] -= self.work[unit]
        self.finished -= self.work[unit] == 0
        del self.work[unit], self.counted[unit]
        self.failed += 1
        self._show()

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
