"""One rendered sequence, ``renders/<seq>/``: its metadata and the paths of its render files."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from blendgen.conventions import PART_BODY, PART_NONE, PART_PROPELLER, frame_name, superres_name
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
        if "objects" not in metadata:
            raise ExportError(f"{directory / 'metadata.json'}: no 'objects' list (rendered by an older "
                              "blendgen, whose passes are not point-sampled): render it again")
        sequence = cls(directory, metadata)
        for frame in numbers:  # check everything before writing anything
            for view in metadata["views"]:
                paths = [sequence.exr(view, frame), sequence.png(view, frame)]
                if sequence.supersample > 1:
                    paths.append(sequence.superres(view, frame))
                for path in paths:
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

    @property
    def supersample(self) -> int:
        return int(self.metadata["supersample"])

    def drone_names(self) -> dict[int, str]:
        return {d["id"]: d["name"] for d in self.metadata["drones"]}

    @cached_property
    def object_tables(self) -> tuple[np.ndarray, np.ndarray]:
        """(drone id, part label) of each Object Index value, as lookup arrays (index 0: no drone)."""
        size = 1 + max((o["index"] for o in self.metadata["objects"]), default=0)
        drone, part = np.zeros(size, np.int32), np.full(size, PART_NONE, np.uint8)
        for o in self.metadata["objects"]:
            drone[o["index"]] = o["drone"]
            part[o["index"]] = PART_PROPELLER if o["propeller"] else PART_BODY
        return drone, part

    def object_motions(self, index: int, to_index: int) -> dict[int, np.ndarray]:
        """{Object Index: 4x4 world motion of that part from frame ``index`` to ``to_index``} (0-based)."""
        def poses(i):
            return {d["id"]: d["parts"] for d in self.metadata["frames"][i]["drones"]}

        here, there = poses(index), poses(to_index)
        return {o["index"]: np.asarray(there[o["drone"]][o["part"]], dtype=float)
                @ np.linalg.inv(np.asarray(here[o["drone"]][o["part"]], dtype=float))
                for o in self.metadata["objects"]}

    def exr(self, view: str, frame: int) -> Path:
        return self.directory / view / f"{frame_name(frame)}.exr"

    def png(self, view: str, frame: int) -> Path:
        return self.directory / view / f"{frame_name(frame)}.png"

    def superres(self, view: str, frame: int) -> Path:
        return self.directory / view / superres_name(frame)
