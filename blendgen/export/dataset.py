"""Export every rendered sequence of a dataset root, then the files spanning all sequences (COCO, YOLO,
the MOTChallenge seqmap, torchvision's layouts)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from blendgen.conventions import frame_name
from blendgen.export.coco import coco_document
from blendgen.export.files import read_json, write_json
from blendgen.export.mot import write_seqmap
from blendgen.export.outputs import resolve_outputs
from blendgen.export.sequence import export_sequence
from blendgen.export.source import ExportError, RenderedSequence
from blendgen.export.torchvision_layout import write_torchvision
from blendgen.export.yolo import write_yolo
from blendgen.formats.masks import read_mask16


def rendered_sequences(root: str | Path) -> list[RenderedSequence]:
    """Every ``root/renders/<seq>/``, in name order, each checked as an export reads it (before anything is
    written)."""
    root = Path(root)
    render_dirs = sorted(p.parent for p in (root / "renders").glob("*/metadata.json"))
    if not render_dirs:
        raise ExportError(f"{root / 'renders'}: no rendered sequences (expected <seq>/metadata.json)")
    return [RenderedSequence.load(render_dir) for render_dir in render_dirs]


def export_dataset(root: str | Path, outputs: dict | None = None, log: Callable[[str], None] = print,
                   sequences: list[RenderedSequence] | None = None,
                   on_frame: Callable[[str, int, float], None] | None = None) -> dict[str, list[str]]:
    """Export ``sequences`` (default: rendered_sequences(root)), then the dataset-wide annotations
    (write_annotations). ``outputs`` overrides flags of every sequence's recipe; ``on_frame(sequence, frame,
    seconds)`` follows progress. Returns the YOLO splits."""
    for seq in rendered_sequences(root) if sequences is None else sequences:
        export_sequence(seq, root, outputs, log,  # called back while seq is this one
                        None if on_frame is None else lambda frame, seconds, _: on_frame(seq.name, frame, seconds))
    return write_annotations(root, outputs, log)


def write_annotations(root: str | Path, outputs: dict | None = None,
                      log: Callable[[str], None] = print) -> dict[str, list[str]]:
    """``annotations/coco_instances.json``, ``yolo/``, the MOTChallenge seqmap and ``torchvision/`` over
    the exported sequences (those with ``training/objects/<seq>.json``) whose outputs ask for them.
    Returns the YOLO splits ({"train": [...], "val": [...]})."""
    root = Path(root)
    exported, rendered = [], []
    for metadata_path in sorted((root / "renders").glob("*/metadata.json")):
        labels = root / "training" / "objects" / f"{metadata_path.parent.name}.json"
        if labels.is_file():
            metadata = read_json(metadata_path)
            flags = resolve_outputs(metadata, outputs)
            exported.append((read_json(labels), flags))
            rendered.append((RenderedSequence(metadata_path.parent, metadata), flags))

    def clean_images(labels):
        clean = root / "training" / "clean" / labels["sequence"]
        return [clean / f"{frame_name(f)}.png" for f in range(1, labels["frame_count"] + 1)]

    def read_mask(sequence, frame):
        return read_mask16(root / "training" / "instance_masks" / sequence / f"{frame_name(frame)}.png")

    coco = [labels for labels, flags in exported if flags["coco"]]
    if coco:
        write_json(root / "annotations" / "coco_instances.json", coco_document(coco, read_mask))
        log(f"COCO: {len(coco)} sequences -> {root / 'annotations' / 'coco_instances.json'}")
    mot = [labels["sequence"] for labels, flags in exported if flags["mot"]]
    if mot:
        write_seqmap(root / "mot", mot)
    yolo = [labels for labels, flags in exported if flags["yolo"]]
    splits = {"train": [], "val": []}
    if yolo:
        splits = write_yolo(root / "yolo", yolo, {labels["sequence"]: clean_images(labels) for labels in yolo})
        log(f"YOLO: train {splits['train']}, val {splits['val']}")
    write_torchvision(root, rendered, log)
    return splits
