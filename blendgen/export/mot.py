"""MOTChallenge ground truth in TrackEval's default layout, with ``mot/`` as its GT_FOLDER:
``mot/blendgen-train/<seq>/{gt/gt.txt, seqinfo.ini, img1/000001.png}`` and the seqmap
``mot/seqmaps/blendgen-train.txt`` (BENCHMARK ``blendgen``, SPLIT_TO_EVAL ``train``: every sequence).

Rows ``frame,id,left,top,w,h,consider,class,visibility`` for visible flyers only: 1-based boxes
(``conventions.one_based_box``), consider = 1 for a box to evaluate (drones; 0 for birds and aircraft),
the MOT class of ``classes`` (birds and aircraft: a distractor), visibility = 1 - occlusion.
"""

from __future__ import annotations

from pathlib import Path

from blendgen.conventions import one_based_box
from blendgen.export.classes import BY_NAME
from blendgen.export.files import link_or_copy, write_text

BENCHMARK, SPLIT = "blendgen", "train"


def sequence_folder(mot_root: Path, sequence: str) -> Path:
    return mot_root / f"{BENCHMARK}-{SPLIT}" / sequence


def seqmap_path(mot_root: Path) -> Path:
    return mot_root / "seqmaps" / f"{BENCHMARK}-{SPLIT}.txt"


def gt_text(labels: dict) -> str:
    rows = sorted((o["frame"], o["id"], o) for o in labels["objects"] if o["box"] is not None)
    return "".join(
        f"{frame},{drone},{b[0]},{b[1]},{b[2]},{b[3]},{int(c.scored)},{c.mot},{1.0 - o['occlusion']:.6f}\n"
        for frame, drone, o in rows for b in [one_based_box(o["box"])] for c in [BY_NAME[o["class"]]]
    )


def seqinfo_text(labels: dict) -> str:
    return (
        "[Sequence]\n"
        f"name={labels['sequence']}\nimDir=img1\nframeRate={labels['fps']:g}\n"
        f"seqLength={labels['frame_count']}\nimWidth={labels['width']}\nimHeight={labels['height']}\n"
        "imExt=.png\n"
    )


def write_mot(directory: Path, labels: dict, images: list[Path]) -> None:
    """Write one sequence into ``directory`` (``sequence_folder``); ``images`` are its clean frames."""
    write_text(directory / "gt" / "gt.txt", gt_text(labels))
    write_text(directory / "seqinfo.ini", seqinfo_text(labels))
    for frame, image in enumerate(images, start=1):
        link_or_copy(image, directory / "img1" / f"{frame:06d}.png")


def write_seqmap(mot_root: Path, sequences: list[str]) -> None:
    """The seqmap naming the sequences (a ``name`` header, then one per line), as TrackEval reads it."""
    write_text(seqmap_path(mot_root), "name\n" + "".join(f"{name}\n" for name in sequences))
