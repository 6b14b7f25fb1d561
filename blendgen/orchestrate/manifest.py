"""The dataset's manifest, ``DIR/manifest.jsonl``: one JSON line per finished piece of work.

A piece is a rendered frame of a sequence (kind ``frame``, ``"frame": N``; frame 1 with the sequence's own
files), an exported frame (kind ``export``, ``"frame": N``, with its ``state``: what the sequence's own
export files need of it, blendgen.export.sequence.ExportedFrame), a sequence's export (kind ``export``,
no frame: the sequence's own files, those its frames' lines do not list), or the dataset-wide annotations
(COCO, YOLO; sequence ``*``). Its line records what made it (the recipe's hash, the blendgen and Blender
versions; for the annotations, the exported sequences they cover) and what it wrote (every file, relative
to DIR, with its size). A piece is done when its line is there, made the same way, and every file it lists
is there with that size: that is what a rerun skips. Lines are only ever appended, by the one process that
runs the batch, and flushed to disk one by one, a frame's as soon as its worker reports it; a line cut
short by a crash is ignored. A ``reset`` line forgets a sequence's earlier lines (``--overwrite``).
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

from blendgen.atomic import check_inside

MANIFEST = "manifest.jsonl"
ORIGIN = ("recipe", "blendgen", "blender")  # what made a sequence's units
ANNOTATIONS = ("annotations", "*")  # the key of the dataset-wide annotations


def recipe_hash(recipe: dict) -> str:
    """A fingerprint of a resolved recipe (its canonical JSON)."""
    text = json.dumps(recipe, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def file_sizes(root: Path, paths) -> dict[str, int]:
    """{path relative to root: size} of files that must all exist."""
    return {Path(p).relative_to(root).as_posix(): Path(p).stat().st_size for p in paths}


@dataclass
class Manifest:
    root: Path
    entries: dict[tuple, dict] = field(default_factory=dict)  # key -> its latest line
    origins: dict[str, dict] = field(default_factory=dict)  # sequence -> how its latest line was made

    @classmethod
    def load(cls, root: str | os.PathLike) -> "Manifest":
        manifest = cls(Path(root))
        path = manifest.root / MANIFEST
        if path.is_file():
            for line in path.read_text(encoding="utf-8").splitlines():
                try:
                    entry = json.loads(line)
                except json.JSONDecodeError:  # the last line of a killed run
                    continue
                manifest._apply(entry)
        return manifest

    @staticmethod
    def key(entry: dict) -> tuple:
        """("frame", sequence, N), ("export", sequence, N), ("export", sequence) or ANNOTATIONS."""
        return entry["kind"], entry["sequence"], *([entry["frame"]] if "frame" in entry else [])

    def _apply(self, entry: dict) -> None:
        sequence = entry["sequence"]
        if entry["kind"] == "reset":
            self.entries = {k: e for k, e in self.entries.items() if e["sequence"] != sequence}
            self.origins.pop(sequence, None)
        else:
            self.entries[self.key(entry)] = entry
            if all(k in entry for k in ORIGIN):
                self.origins[sequence] = {k: entry[k] for k in ORIGIN}

    def record(self, entry: dict) -> None:
        """Append ``entry`` (a finished unit, or a reset) and flush it to disk."""
        check_inside(self.root / MANIFEST)
        with open(self.root / MANIFEST, "a", encoding="utf-8") as handle:
            handle.write(json.dumps(entry, sort_keys=True) + "\n")
            handle.flush()
            os.fsync(handle.fileno())
        self._apply(entry)

    def sequence_origin(self, sequence: str) -> dict | None:
        """How the sequence's recorded work was made ({recipe, blendgen, blender}), or None."""
        return self.origins.get(sequence)

    def exported(self) -> dict[str, str]:
        """{sequence: recipe hash} of the recorded exports (of whole sequences)."""
        return {e["sequence"]: e["recipe"] for e in self.entries.values() if e["kind"] == "export" and "frame" not in e}

    def done(self, key: tuple, made: dict) -> bool:
        """Whether ``key`` is finished, made as ``made`` says (fields of its line), with all its files
        in place."""
        entry = self.entries.get(key)
        if entry is None or any(entry.get(k) != v for k, v in made.items()):
            return False
        for name, size in entry["files"].items():
            path = self.root / name
            if not path.is_file() or path.stat().st_size != size:
                return False
        return True

