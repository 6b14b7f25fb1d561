"""The dataset in the layouts torchvision's flow and stereo loaders read (``torchvision/``), all hard links
to the files under ``training/`` plus a KITTI index mapping:

    torchvision/flow/Sintel/training/clean|final|flow/<seq>/    torchvision.datasets.Sintel
    torchvision/flow/KittiFlow/training/image_2/000000_10.png   frame t (and _11.png: t+1), frames 1..N-1
    torchvision/flow/KittiFlow/training/flow_occ/, flow_noc/    torchvision.datasets.KittiFlow
    torchvision/stereo/Sintel/training/clean_left|clean_right|final_left|final_right|disparities|
                                      occlusions|outofframe/<seq>/   torchvision.datasets.SintelStereo
    torchvision/stereo/Kitti2015/training/image_2|image_3|disp_occ_0|disp_occ_1/000000_10.png
                                                                torchvision.datasets.Kitti2015Stereo
    torchvision/{flow/KittiFlow,stereo/Kitti2015}/train_mapping.txt   "<seq> <t>" per KITTI index, in order

MPI Sintel's flow and stereo downloads both unpack into ``Sintel/training/`` and both name a folder
``occlusions/`` (flow occlusions there, stereo ones here), hence one root for the flow loaders and one
for the stereo loaders. KITTI numbers the frames t = 1..N-1 of the sequences in name order, 6 digits.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from pathlib import Path

from blendgen.atomic import remove
from blendgen.conventions import frame_name
from blendgen.export.files import link_or_copy, write_text
from blendgen.export.source import ExportError, RenderedSequence

FOLDER = "torchvision"
# the folders of each Sintel tree: {name there: product under training/}
SINTEL_FLOW = {"clean": "clean", "final": "final", "flow": "flow"}
SINTEL_STEREO = {"clean_left": "clean_left", "clean_right": "clean_right", "final_left": "final_left",
                 "final_right": "final_right", "disparities": "disparities",
                 "occlusions": "occlusions_stereo", "outofframe": "outofframe"}
# the files of each KITTI tree: {(folder, suffix of <index>): (product under training/, frame t + offset)}
KITTI_FLOW = {("image_2", "_10"): ("clean", 0), ("image_2", "_11"): ("clean", 1),
              ("flow_occ", "_10"): ("flow_kitti", 0), ("flow_noc", "_10"): ("flow_kitti_noc", 0)}
KITTI_STEREO = {("image_2", "_10"): ("clean_left", 0), ("image_3", "_10"): ("clean_right", 0),
                ("disp_occ_0", "_10"): ("disparities_kitti", 0), ("disp_occ_1", "_10"): ("disparities_kitti_next", 0)}


def _passes(folders: dict[str, str], final: bool) -> dict[str, str]:
    """``folders`` without the final pass's unless ``final``."""
    return {name: product for name, product in folders.items() if final or not name.startswith("final")}


def _sintel_links(root: Path, tree: Path, seq: RenderedSequence, products: dict[str, str]) -> Iterator[tuple]:
    for name, product in products.items():
        last = seq.frame_count - 1 if product == "flow" else seq.frame_count
        suffix = ".flo" if product == "flow" else ".png"
        for frame in range(1, last + 1):
            file = f"{frame_name(frame)}{suffix}"
            yield root / "training" / product / seq.name / file, tree / "training" / name / seq.name / file


def _kitti_links(root: Path, tree: Path, sequences: list[RenderedSequence],
                 products: dict[str, tuple[str, int]]) -> tuple[list[tuple], str]:
    """Links for KITTI files ``<index>_10.png``: ``products`` maps a KITTI folder and suffix to the
    product under training/ and the frame offset (0: t, 1: t+1). Also the mapping file's text."""
    links, mapping = [], []
    for seq in sequences:
        for frame in range(1, seq.frame_count):
            index = len(mapping)
            mapping.append(f"{seq.name} {frame}\n")
            for (folder, suffix), (product, offset) in products.items():
                src = root / "training" / product / seq.name / f"{frame_name(frame + offset)}.png"
                links.append((src, tree / "training" / folder / f"{index:06d}{suffix}.png"))
    return links, "".join(mapping)


def _remove_others(tree: Path, keep: set[Path]) -> None:
    """Delete every file (and then empty folder) below ``tree`` that is not in ``keep``."""
    for folder, _, files in os.walk(tree, topdown=False):
        for name in files:
            if Path(folder, name) not in keep:
                remove(Path(folder, name))
        if not os.listdir(folder):
            remove(folder)


def write_torchvision(root: str | Path, sequences: list[tuple[RenderedSequence, dict]],
                      log: Callable[[str], None] = print) -> None:
    """Write ``root/torchvision/`` for the exported ``sequences`` (each with its outputs flags) that ask for
    it, and remove what it held of others. The flow loaders get the sequences with flow, the stereo ones
    the stereo sequences with disparity. SintelStereo pairs the images and the disparities of all
    sequences in sorted order, so its final pass is left out unless each of its sequences has one."""
    root = Path(root)
    tree = root / FOLDER
    chosen = sorted(((seq, flags) for seq, flags in sequences if flags[FOLDER]), key=lambda item: item[0].name)
    flow = [seq for seq, flags in chosen if flags["flow"]]
    stereo = [seq for seq, flags in chosen if seq.stereo and flags["disparity"]]
    without_final = [seq.name for seq in stereo if seq.final is None]
    if 0 < len(without_final) < len(stereo):
        log(f"torchvision: SintelStereo without the final pass (none in {', '.join(without_final)})")
    links = []
    for seq in flow:
        links += _sintel_links(root, tree / "flow" / "Sintel", seq, _passes(SINTEL_FLOW, seq.final is not None))
    for seq in stereo:
        links += _sintel_links(root, tree / "stereo" / "Sintel", seq, _passes(SINTEL_STEREO, not without_final))
    mappings = {}
    for folder, of, products in ((tree / "flow" / "KittiFlow", flow, KITTI_FLOW),
                                 (tree / "stereo" / "Kitti2015", stereo, KITTI_STEREO)):
        if of:
            kitti, mappings[folder / "train_mapping.txt"] = _kitti_links(root, folder, of, products)
            links += kitti
    for src, dst in links:
        if not src.is_file():
            raise ExportError(f"{src}: missing, though {dst.relative_to(root)} needs it: export the dataset again")
        link_or_copy(src, dst)
    for path, text in mappings.items():
        write_text(path, text)
    _remove_others(tree, {dst for _, dst in links} | set(mappings))
    if chosen:
        log(f"torchvision: {len(flow)} flow and {len(stereo)} stereo sequences -> {tree}")
