"""Find a dataset's sequences and frame files: a blendgen dataset root or an MPI Sintel root."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from blendgen.errors import UserError

PASSES = ("clean", "final")
BLENDGEN, SINTEL = "blendgen", "mpi-sintel"

EXPECTED = (
    "a blendgen dataset (training/ with renders/ or training/objects/) or an MPI Sintel root "
    "(training/flow/<scene>/frame_0001.flo, training/clean|final/<scene>/frame_0001.png)"
)


class StatsError(UserError):
    """Bad input for `blendgen stats`; the message is one line naming the path and what was expected."""


@dataclass(frozen=True)
class Sequence:
    """One sequence's files; frame lists are (frame number, path) in frame order."""

    name: str
    flow: tuple[tuple[int, Path], ...]
    images: tuple[tuple[int, Path], ...]
    depth: tuple[tuple[int, Path], ...]
    masks: Path | None  # training/instance_masks/<seq>/ when it exists
    objects: Path | None  # training/objects/<seq>.json
    metadata: Path | None  # renders/<seq>/metadata.json

    def file_count(self) -> int:
        """Files read by the statistics (progress units)."""
        return len(self.flow) + len(self.images) + len(self.depth) + (self.objects is not None)


@dataclass(frozen=True)
class Dataset:
    root: Path
    layout: str
    sequences: tuple[Sequence, ...]
    notes: tuple[str, ...]  # statistics skipped, and why


def _frames(folder: Path, suffix: str) -> tuple[tuple[int, Path], ...]:
    if not folder.is_dir():
        return ()
    pattern = re.compile(rf"frame_(\d{{4,}}){re.escape(suffix)}")
    frames = []
    for path in folder.iterdir():
        if path.suffix != suffix or path.name.startswith("."):
            continue
        match = pattern.fullmatch(path.name)
        if not match:
            raise StatsError(f"{path}: unexpected file name (expected frame_XXXX{suffix}, frames from 1)")
        frames.append((int(match.group(1)), path))
    return tuple(sorted(frames))


def _subdirs(folder: Path) -> set[str]:
    return {p.name for p in folder.iterdir() if p.is_dir()} if folder.is_dir() else set()


def detect_layout(root: Path) -> str:
    """BLENDGEN or SINTEL; StatsError for anything else."""
    training = root / "training"
    if not root.is_dir():
        raise StatsError(f"{root}: not a directory (expected {EXPECTED})")
    if (root / "renders").is_dir() or (training / "objects").is_dir():
        return BLENDGEN
    if any(_subdirs(training / name) for name in ("flow", *PASSES)):
        return SINTEL
    raise StatsError(f"{root}: unknown dataset layout (expected {EXPECTED})")


def scan(root: Path, pass_name: str) -> Dataset:
    """Every sequence of the dataset at ``root``; StatsError when it has none or is malformed."""
    root = Path(root)
    layout = detect_layout(root)
    training = root / "training"
    objects_dir = training / "objects"
    objects = {p.stem: p for p in objects_dir.glob("*.json")} if objects_dir.is_dir() else {}
    names = sorted(
        _subdirs(training / "flow") | _subdirs(training / pass_name) | _subdirs(training / "depth") | set(objects)
    )
    sequences = []
    for name in names:
        metadata = root / "renders" / name / "metadata.json"
        masks = training / "instance_masks" / name
        seq = Sequence(
            name=name,
            flow=_frames(training / "flow" / name, ".flo"),
            images=_frames(training / pass_name / name, ".png"),
            depth=_frames(training / "depth" / name, ".dpt"),
            masks=masks if masks.is_dir() else None,
            objects=objects.get(name),
            metadata=metadata if metadata.is_file() else None,
        )
        if seq.file_count():
            sequences.append(seq)
    if not sequences:
        raise StatsError(
            f"{root}: no frames found (expected training/flow/<seq>/frame_XXXX.flo, "
            f"training/{pass_name}/<seq>/frame_XXXX.png or training/objects/<seq>.json)"
        )
    return Dataset(root, layout, tuple(sequences), _notes(sequences, pass_name))


def _notes(sequences: list[Sequence], pass_name: str) -> tuple[str, ...]:
    checks = (
        ("flow statistics", "training/flow/<seq>/*.flo", lambda s: s.flow),
        ("image statistics", f"training/{pass_name}/<seq>/*.png", lambda s: s.images),
        ("depth statistics", "training/depth/<seq>/*.dpt", lambda s: s.depth),
        ("drone-pixel statistics", "training/instance_masks/<seq>/", lambda s: s.masks),
        ("drone statistics", "training/objects/<seq>.json", lambda s: s.objects),
    )
    return tuple(
        f"{what} skipped: no {where}" for what, where, has in checks if not any(has(s) for s in sequences)
    )
