"""Find a dataset's sequences and frame files: a blendgen dataset root, an MPI Sintel root, a YOLO set
(a folder with images/ and labels/, or its data.yaml) or a plain folder of images."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import yaml

from blendgen.errors import UserError

PASSES = ("clean", "final")
BLENDGEN, SINTEL, YOLO, IMAGES = "blendgen", "mpi-sintel", "yolo", "images"
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg")  # of plain and YOLO image folders, any case
YOLO_SPLITS = ("train", "val", "test")

EXPECTED = (
    "a blendgen dataset (training/ with renders/ or training/objects/), an MPI Sintel root "
    "(training/flow/<scene>/frame_0001.flo, training/clean|final/<scene>/frame_0001.png), a YOLO set "
    "(images/ and labels/, or its data.yaml) or a folder of PNG/JPEG images"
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
    yolo_labels: tuple[tuple[int, Path], ...] = ()  # a YOLO set's label files, by frame (none: no objects)
    class_names: tuple[str, ...] = ()  # a YOLO set's class names, by class index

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


def _is_image(path: Path) -> bool:
    return path.suffix.lower() in IMAGE_SUFFIXES and not path.name.startswith(".")


def _images_under(folder: Path) -> list[Path]:
    """Image files under ``folder``, recursively, in path order; hidden folders and report folders (with a
    stats.json: `blendgen stats` output, its gallery included) left out."""
    found = []
    for path in sorted(folder.iterdir()):
        if path.is_dir():
            if not path.name.startswith(".") and not (path / "stats.json").is_file():
                found += _images_under(path)
        elif _is_image(path):
            found.append(path)
    return found


def detect_layout(root: Path) -> str:
    """BLENDGEN, SINTEL, YOLO or IMAGES; StatsError for anything else."""
    training = root / "training"
    if root.is_file() and root.suffix in (".yaml", ".yml"):
        return YOLO
    if not root.is_dir():
        raise StatsError(f"{root}: not a directory (expected {EXPECTED})")
    if (root / "renders").is_dir() or (training / "objects").is_dir():
        return BLENDGEN
    if any(_subdirs(training / name) for name in ("flow", *PASSES)):
        return SINTEL
    if (root / "images").is_dir() and (root / "labels").is_dir():
        return YOLO
    if _images_under(root):
        return IMAGES
    raise StatsError(f"{root}: unknown dataset layout (expected {EXPECTED})")


def _numbered(paths: list[Path]) -> tuple[tuple[int, Path], ...]:
    return tuple((i, path) for i, path in enumerate(paths, start=1))


def _image_sequence(name: str, paths: list[Path], **extra) -> Sequence:
    return Sequence(name=name, flow=(), images=_numbered(paths), depth=(), masks=None, objects=None, metadata=None,
                    **extra)


def scan_images(root: Path) -> Dataset:
    """A plain folder of images: one sequence per folder holding images (named by its path below ``root``)."""
    folders: dict[Path, list[Path]] = {}
    for path in _images_under(root):
        folders.setdefault(path.parent, []).append(path)
    sequences = [_image_sequence(folder.relative_to(root).as_posix() if folder != root else root.resolve().name,
                                 paths) for folder, paths in folders.items()]
    return Dataset(root, IMAGES, tuple(sequences), ("flow, depth and drone statistics skipped: a folder of images",))


def _yolo_config(path: Path) -> tuple[Path, list[Path], tuple[str, ...]]:
    """A data.yaml's base folder, image folders (train, val, test; each once) and class names."""
    try:
        config = yaml.safe_load(path.read_text())
        if not isinstance(config, dict):
            raise ValueError("not a mapping")
        base = (path.parent / str(config.get("path") or "")).resolve() if config.get("path") else path.parent
        folders = []
        for split in YOLO_SPLITS:
            entries = config.get(split) or []
            for entry in [entries] if isinstance(entries, str) else entries:
                folder = base / str(entry)
                if folder.resolve() not in [f.resolve() for f in folders]:
                    folders.append(folder)
        names = config.get("names") or {}
        names = dict(enumerate(names)) if isinstance(names, list) else {int(k): str(v) for k, v in names.items()}
    except (OSError, ValueError, TypeError, AttributeError, yaml.YAMLError) as exc:
        raise StatsError(f"{path}: unreadable YOLO data.yaml ({exc}; expected a mapping with train/val/test "
                         "image folders and names)") from None
    count = max(names, default=-1) + 1
    return base, folders, tuple(names.get(i, str(i)) for i in range(count))


def yolo_label(image: Path) -> Path:
    """Where a YOLO set keeps an image's labels: the last images/ folder of its path as labels/, .txt."""
    parts = list(image.parts)
    i = len(parts) - 1 - parts[::-1].index("images")
    return Path(*parts[:i], "labels", *parts[i + 1:]).with_suffix(".txt")


def scan_yolo(root: Path) -> Dataset:
    """A YOLO set: its data.yaml (``root`` itself, or root/data.yaml) names the image folders and the class
    names; without one, every folder of images under root/images is a split. One sequence per image
    folder; an image without a label file shows no object (as ultralytics reads it)."""
    config = root if root.is_file() else root / "data.yaml"
    if config.is_file():
        base, folders, names = _yolo_config(config)
    else:
        base, names = root, ()
        folders = sorted({p.parent for p in _images_under(root / "images")})
    sequences = []
    for folder in folders:
        if not folder.is_dir():
            raise StatsError(f"{config}: image folder {folder} does not exist")
        paths = _images_under(folder)
        if "images" not in folder.parts:
            raise StatsError(f"{folder}: a YOLO image folder must lie under an images/ folder (labels/ beside it)")
        labels = tuple((i, yolo_label(p)) for i, p in _numbered(paths) if yolo_label(p).is_file())
        name = folder.relative_to(base).as_posix() if folder.is_relative_to(base) else folder.name
        sequences.append(_image_sequence(name, paths, yolo_labels=labels, class_names=names))
    return Dataset(base if root.is_file() else root, YOLO, tuple(s for s in sequences if s.images),
                   ("flow and depth statistics skipped: a YOLO set",))


def scan(root: Path, pass_name: str) -> Dataset:
    """Every sequence of the dataset at ``root``; StatsError when it has none or is malformed."""
    root = Path(root)
    layout = detect_layout(root)
    if layout in (YOLO, IMAGES):
        dataset = scan_yolo(root) if layout == YOLO else scan_images(root)
        if not dataset.sequences:
            raise StatsError(f"{root}: no images found (expected {', '.join(IMAGE_SUFFIXES)} files)")
        return dataset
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
