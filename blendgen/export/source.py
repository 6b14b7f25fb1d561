"""One rendered sequence, ``renders/<seq>/``: its metadata and the paths of its render files."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from blendgen.conventions import frame_name
from blendgen.errors import UserError
from blendgen.export.files import read_json


class ExportError(UserError):
    """A render folder that cannot be exported (missing or inconsistent files)."""


@dataclass
class RenderedSequence:
    directory: Path
    metadata: dict

    @classmethod
    def load(cls, directory: str | Path) -> "RenderedSequence":
        directory = Path(directory)
        metadata = read_json(directory / "metadata.json")
        numbers = [f["frame"] for f in metadata["frames"]]
        if numbers != list(range(1, len(numbers) + 1)):
            raise ExportError(f"{directory}: frames must be numbered 1..N in order, got {numbers[:5]}...")
        sequence = cls(directory, metadata)
        for frame in numbers:  # check everything before writing anything
            for view in metadata["views"]:
                for path in (sequence.exr(view, frame), sequence.png(view, frame)):
                    if not path.is_file():
                        raise ExportError(f"{path}: missing (expected a render of frame {frame}, view {view})")
        return sequence

    @property
    def name(self) -> str:
        return self.metadata["sequence"]

    @property
    def size(self) -> tuple[int, int]:
        width, height = self.metadata["resolution"]
        return int(width), int(height)

    @property
    def frame_count(self) -> int:
        return len(self.metadata["frames"])

    @property
    def stereo(self) -> bool:
        return "right" in self.metadata["views"] and self.metadata.get("baseline") is not None

    def K(self, view: str = "left") -> np.ndarray:
        return np.asarray(self.metadata["intrinsics"][view], dtype=float)

    def camera_pose(self, index: int, view: str = "left") -> np.ndarray:
        """world_from_camera of the frame at 0-based ``index``."""
        return np.asarray(self.metadata["frames"][index]["cameras"][view]["world_from_camera"], dtype=float)

    def drone_names(self) -> dict[int, str]:
        return {d["id"]: d["name"] for d in self.metadata["drones"]}

    def exr(self, view: str, frame: int) -> Path:
        return self.directory / view / f"{frame_name(frame)}.exr"

    def png(self, view: str, frame: int) -> Path:
        return self.directory / view / f"{frame_name(frame)}.png"
