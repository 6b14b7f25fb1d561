"""MOTChallenge ground truth: ``mot/<seq>/{gt/gt.txt, seqinfo.ini, img1/000001.png}``.

Rows ``frame,id,left,top,w,h,1,1,visibility`` for visible drones only (class 1, the class MOT
evaluators score by default); visibility = 1 - occlusion; boxes in pixel-edge coordinates.
"""

from __future__ import annotations

from pathlib import Path

from blendgen.export.files import link_or_copy, write_text


def gt_text(labels: dict) -> str:
    rows = sorted((o["frame"], o["id"], o) for o in labels["objects"] if o["box"] is not None)
    return "".join(
        f"{frame},{drone},{b[0]},{b[1]},{b[2]},{b[3]},1,1,{1.0 - o['occlusion']:.6f}\n"
        for frame, drone, o in rows for b in [o["box"]]
    )


def seqinfo_text(labels: dict) -> str:
    return (
        "[Sequence]\n"
        f"name={labels['sequence']}\nimDir=img1\nframeRate={labels['fps']:g}\n"
        f"seqLength={labels['frame_count']}\nimWidth={labels['width']}\nimHeight={labels['height']}\n"
        "imExt=.png\n"
    )


def write_mot(directory: Path, labels: dict, images: list[Path]) -> None:
    """Write one sequence into ``directory`` (mot/<seq>); ``images`` are the frames' clean images."""
    write_text(directory / "gt" / "gt.txt", gt_text(labels))
    write_text(directory / "seqinfo.ini", seqinfo_text(labels))
    for frame, image in enumerate(images, start=1):
        link_or_copy(image, directory / "img1" / f"{frame:06d}.png")
