"""One rendered sequence, ``renders/<seq>/``: its metadata and the paths of its render files."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from blendgen.atomic import is_temporary
from blendgen.conventions import (PART_BODY, PART_NONE, PART_PROPELLER, PART_WING, final_name, frame_name,
                                  superres_name)
from blendgen.errors import UserError
from blendgen.export.files import read_json
from blendgen.export.metadata_check import MetadataError, check_metadata
from blendgen.exr import exr_size
from blendgen.formats.integrity import IncompleteFile, check_complete
from blendgen.formats.masks import png_size
from blendgen.lens import Lens
from blendgen.recipe.schema import NAME


class ExportError(UserError):
    """A render folder that cannot be exported (missing or inconsistent files)."""


def render_views(recipe: dict) -> list[str]:
    """The views a recipe renders: left, and right for a stereo camera."""
    return ["left", "right"] if recipe["camera"]["baseline"] is not None else ["left"]


def setup_files(recipe: dict) -> list[str]:
    """A sequence's own files in ``renders/<seq>/``, written once (by the unit that renders frame 1)."""
    built_in = recipe.get("birds") or recipe.get("aircraft") or any(not d.get("library") for d in recipe["drones"])
    library = ["drones.blend"] if built_in else []
    return ["metadata.json", "meshes.npz", "scene.blend", *library]


def sensor_enabled(recipe: dict) -> bool:
    """Whether the final pass goes through the sensor model (metadata of older renders have no sensor)."""
    sensor = recipe["render"].get("sensor")
    return isinstance(sensor, dict) and sensor.get("enabled") is True


def frame_files(recipe: dict, frame: int) -> list[str]:
    """The render files of one frame of a (resolved) recipe, relative to ``renders/<seq>/``."""
    names = [f"{frame_name(frame)}.exr", f"{frame_name(frame)}.png"]
    if recipe["ground_truth"]["supersample"] > 1:
        names.append(superres_name(frame))
    if recipe["render"]["final"]["enabled"]:
        names.append(final_name(frame, ".exr" if sensor_enabled(recipe) else ".png"))
    return [f"{view}/{name}" for view in render_views(recipe) for name in names]


@dataclass
class RenderedSequence:
    directory: Path
    metadata: dict
    _rays: dict = field(default_factory=dict, repr=False, compare=False)  # (view, scale) -> Lens.rays

    @classmethod
    def load(cls, directory: str | Path, frames: range | None = None) -> "RenderedSequence":
        """The render folder, after checking everything an export reads: its metadata (metadata_check),
        and that its render files are there (those of ``frames`` when given: the rest is still rendering),
        all of them and only them, of the metadata's size."""
        directory = Path(directory)
        path = directory / "metadata.json"
        try:
            metadata = read_json(path)
        except (OSError, UnicodeDecodeError, ValueError) as e:
            raise ExportError(f"{path}: expected the JSON metadata of a render, got an unreadable file ({e})") from None
        if isinstance(metadata, dict) and "frames" in metadata and "objects" not in metadata:
            raise ExportError(f"{path}: no 'objects' list (rendered by an older blendgen, whose passes are not "
                              "point-sampled): render it again")
        try:
            check_metadata(metadata)
        except MetadataError as e:
            raise ExportError(f"{path}: {e}") from None
        if metadata["sequence"] != directory.name or not re.fullmatch(NAME, directory.name):
            raise ExportError(f"{path}: sequence: expected {directory.name!r} (the folder's name, matching "
                              f"{NAME}), got {metadata['sequence']!r}")
        sequence = cls(directory, metadata)
        sequence._check_files(range(1, sequence.frame_count + 1) if frames is None else frames)
        return sequence

    def _check_files(self, frames: range) -> None:
        """Every render file of ``frames`` there and of the right size, no other frame's beside them
        (checked before anything is written)."""
        expected, checked = set(), set()
        for frame in range(1, self.frame_count + 1):
            names = frame_files(self.metadata["recipe"], frame)
            expected |= set(names)
            checked |= set(names) if frame in frames else set()
        for name in sorted(checked):
            path = self.directory / name
            if not path.is_file():
                raise ExportError(f"{path}: missing (expected a render of frame {int(name[-8:-4])}, view "
                                  f"{name.split('/')[0]})")
            scale = self.supersample if path.name.startswith("superres_") else 1
            try:
                check_complete(path)
                size = png_size(path) if path.suffix == ".png" else exr_size(path)
            except OSError as e:
                raise ExportError(str(e)) from None
            except IncompleteFile as e:
                raise ExportError(f"{e}: render it again") from None
            if size != (self.size[0] * scale, self.size[1] * scale):
                raise ExportError(f"{path}: {size[0]}x{size[1]} px, but the metadata says "
                                  f"{self.size[0] * scale}x{self.size[1] * scale} (a render of another resolution)")
        for view in self.metadata["views"]:
            for path in sorted((self.directory / view).glob("*_[0-9][0-9][0-9][0-9].*")):
                if f"{view}/{path.name}" not in expected and not is_temporary(path.name):  # one being rendered
                    raise ExportError(f"{path}: not a file of this render ({self.frame_count} frames, "
                                      "as the metadata says): left from an earlier one?")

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

    def lens(self, view: str = "left", scale: int = 1) -> Lens:
        """The view's lens (metadata ``intrinsics`` and ``lens``), on the grid of sub-pixels for ``scale`` > 1."""
        lens = Lens.from_metadata(self.metadata, view)
        return lens.supersampled(scale) if scale > 1 else lens

    def rays(self, view: str = "left", scale: int = 1):
        """The pixel-centre rays (H,W,3), z = 1, of the view's lens at ``scale`` (computed once)."""
        key = (view, scale)
        if key not in self._rays:
            width, height = self.size
            self._rays[key] = self.lens(view, scale).rays(width * scale, height * scale)
        return self._rays[key]

    def camera_pose(self, index: int, view: str = "left") -> np.ndarray:
        """world_from_camera of the frame at 0-based ``index``."""
        return np.asarray(self.metadata["frames"][index]["cameras"][view]["world_from_camera"], dtype=float)

    @property
    def supersample(self) -> int:
        return int(self.metadata["supersample"])

    @property
    def final(self) -> dict | None:
        """The recipe's ``render.final`` block when the final pass is enabled, else None."""
        final = self.metadata["recipe"]["render"]["final"]
        return final if final["enabled"] else None

    def drones(self) -> dict[int, dict]:
        """The metadata's ``drones`` entries (drones and birds) by id."""
        return {d["id"]: d for d in self.metadata["drones"]}

    @cached_property
    def object_tables(self) -> tuple[np.ndarray, np.ndarray]:
        """(drone id, part label) of each Object Index value, as lookup arrays (index 0: no drone)."""
        size = 1 + max((o["index"] for o in self.metadata["objects"]), default=0)
        drone, part = np.zeros(size, np.int32), np.full(size, PART_NONE, np.uint8)
        for o in self.metadata["objects"]:
            if o["drone"] == 0:  # a moving part of the world (a wind turbine's rotor): no drone's
                continue
            drone[o["index"]] = o["drone"]
            part[o["index"]] = PART_WING if o["wing"] else PART_PROPELLER if o["propeller"] else PART_BODY
        return drone, part

    def object_motions(self, index: int, to_index: int) -> dict[int, np.ndarray]:
        """{Object Index: 4x4 world motion of that part from frame ``index`` to ``to_index``} (0-based)."""
        def poses(i):  # drone 0: the world's moving parts
            frame = self.metadata["frames"][i]
            return {0: frame.get("world", {}), **{d["id"]: d["parts"] for d in frame["drones"]}}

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
