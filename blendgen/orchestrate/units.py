"""Units of work: a range of a sequence's frames to render, or a sequence's export.

Units are independent: each runs in its own process (a Blender for a render), and what it writes is
complete or absent (every file is written atomically). A frame is the unit of resume: its files (frame
1's include the sequence's own files, metadata and .blend, which the unit rendering frame 1 writes
first) are recorded in the manifest as soon as it is rendered. The render units cover the frames still
missing: one unit per stretch of consecutive missing frames, cut into ``--chunk`` frames, or, when
there are fewer stretches than workers, into as many even pieces as keep every worker busy. A
sequence's export waits for all its renders; while they run, stretches of frames whose neighbours are
rendered are exported ahead (``export_ahead``), by export units of their own, so that a kill loses few
exported frames too.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from blendgen.export.source import frame_files, setup_files


@dataclass(frozen=True)
class Unit:
    kind: str  # "render" | "export"
    sequence: str
    first: int = 0  # frames first..last: a render unit's, or an export's ahead of the renders; none: the
    last: int = 0  # sequence's export (its frames left, then the sequence's own files)

    @property
    def key(self) -> tuple:
        return (self.kind, self.sequence, *((self.first, self.last) if self.last else ()))

    @property
    def name(self) -> str:
        """Human- and file-name-friendly: ``render demo 1-24``, file stem ``render_demo_0001-0024``."""
        return f"{self.kind} {self.sequence}" + (f" {self.first}-{self.last}" if self.last else "")

    @property
    def stem(self) -> str:
        frames = f"_{self.first:04d}-{self.last:04d}" if self.last else ""
        return f"{self.kind}_{self.sequence}{frames}"

    @property
    def frames(self) -> int:
        return self.last - self.first + 1 if self.last else 0


def stretches(frames) -> list[tuple[int, int]]:
    """(first, last) of each run of consecutive numbers in the sorted ``frames``."""
    runs: list[list[int]] = []
    for frame in frames:
        if runs and frame == runs[-1][1] + 1:
            runs[-1][1] = frame
        else:
            runs.append([frame, frame])
    return [(first, last) for first, last in runs]


def render_units(missing: dict[str, list[int]], chunk: int | None, workers: int) -> list[Unit]:
    """The render units over ``missing`` ({sequence: its sorted frames to render}): pieces of ``chunk``
    frames, or by default whole stretches, cut evenly when there are fewer stretches than ``workers``."""
    runs = [(name, first, last) for name, frames in missing.items() for first, last in stretches(frames)]
    size = chunk
    if size is None and 0 < len(runs) < workers:
        size = -(-sum(last - first + 1 for _, first, last in runs) // workers)
    units = []
    for name, first, last in runs:
        step = size or last - first + 1
        units += [Unit("render", name, a, min(a + step - 1, last)) for a in range(first, last + 1, step)]
    return units


AHEAD = 8  # the fewest frames an export ahead of the renders takes on (it costs a process start)


def export_ahead(frames: int, rendered: set[int], exported: set[int], first: int) -> tuple[int, int] | None:
    """(first, last): the stretch from ``first`` (not ``exported``) that can be exported while the rest of a
    sequence of ``frames`` renders: none of it exported, each frame with its neighbours ``rendered``, short
    of the last frame (the whole export's), at least AHEAD frames and a tenth of the sequence; or None."""
    if first > 1 and first - 1 not in rendered:
        return None
    last = first - 1
    while last + 1 < frames and {last + 1, last + 2} <= rendered and last + 1 not in exported:
        last += 1
    return (first, last) if last - first + 1 >= max(AHEAD, -(-frames // 10)) else None


def frame_outputs(root: Path, recipe: dict, frame: int) -> list[Path]:
    """The files rendering ``frame`` writes (frame 1: the sequence's own files too)."""
    names = (setup_files(recipe) if frame == 1 else []) + frame_files(recipe, frame)
    return [Path(root) / "renders" / recipe["name"] / name for name in names]
