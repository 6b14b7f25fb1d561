"""Units of work: a sequence's render (all of it, or a range of its frames) or a sequence's export.

Units are independent: each runs in its own process (a Blender for a render), and what it writes is
complete or absent (every file is written atomically). The render unit holding frame 1 also writes
the sequence's own files (metadata, meshes, scene.blend); a sequence's export waits for all its renders.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from blendgen.export.source import frame_files, setup_files


@dataclass(frozen=True)
class Unit:
    kind: str  # "render" | "export"
    sequence: str
    first: int = 0  # frames first..last (render units)
    last: int = 0

    @property
    def key(self) -> tuple:
        frames = (self.first, self.last) if self.kind == "render" else ()
        return (self.kind, self.sequence, *frames)

    @property
    def name(self) -> str:
        """Human- and file-name-friendly: ``render demo 1-24``, file stem ``render_demo_0001-0024``."""
        return f"{self.kind} {self.sequence}" + (f" {self.first}-{self.last}" if self.kind == "render" else "")

    @property
    def stem(self) -> str:
        frames = f"_{self.first:04d}-{self.last:04d}" if self.kind == "render" else ""
        return f"{self.kind}_{self.sequence}{frames}"

    @property
    def frames(self) -> int:
        return self.last - self.first + 1 if self.kind == "render" else 0


def render_units(recipe: dict, chunk: int | None) -> list[Unit]:
    """The render units of one sequence: ``chunk`` frames each (default: the whole sequence)."""
    n = recipe["frames"]
    size = chunk or n
    return [Unit("render", recipe["name"], first, min(first + size - 1, n)) for first in range(1, n + 1, size)]


def render_outputs(root: Path, recipe: dict, unit: Unit) -> list[Path]:
    """The files a render unit writes."""
    folder = Path(root) / "renders" / recipe["name"]
    names = setup_files(recipe) if unit.first == 1 else []
    for frame in range(unit.first, unit.last + 1):
        names += frame_files(recipe, frame)
    return [folder / name for name in names]
