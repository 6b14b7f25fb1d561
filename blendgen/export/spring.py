"""The super-resolved ground truth in the Spring benchmark's layout (``spring/train/<seq>/``), so that
Spring's readers and loaders run on it unchanged:

    flow_FW_left/flow_FW_left_0001.flo5   forward flow, frames 1..N-1 (kH,kW,2)
    flow_BW_left/flow_BW_left_0002.flo5   backward flow, frames 2..N
    disp1_left/disp1_left_0001.dsp5       left disparity (kH,kW) (stereo)
    frame_left/frame_left_0001.png        the clean images (frame_right/ for stereo)
    maps/detailmap_flow_FW_left/, detailmap_flow_BW_left/, detailmap_disp1_left/, rigidmap_FW_left/,
    rigidmap_BW_left/, skymap_left/       the maps of training/detail*, rigid, sky (standard resolution)
    cam_data/intrinsics.txt               per frame: fx fy cx cy (blendgen's pixel-centre convention)
    cam_data/extrinsics.txt               per frame: world -> camera 4x4, row-major (OpenCV axes)

Images and maps are hard links to the files under ``training/``; the .flo5/.dsp5 files are written by
blendgen.export.superres.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from blendgen.export.files import link_or_copy, write_text
from blendgen.export.source import RenderedSequence


class SpringLayout:
    def __init__(self, root: Path, sequence: str):
        self.folder = Path(root) / "spring" / "train" / sequence

    def file(self, product: str, frame: int, suffix: str, maps: bool = False) -> Path:
        folder = self.folder / "maps" if maps else self.folder
        return folder / product / f"{product}_{frame:04d}{suffix}"


def _matrix_lines(rows) -> str:
    return "".join(" ".join(f"{v:.17g}" for v in row) + "\n" for row in rows)


def link_spring_tree(seq: RenderedSequence, spring: SpringLayout, training) -> None:
    """Link the images and maps written under ``training/`` into the Spring tree and write cam_data;
    ``training(product, frame, suffix)`` names a file under ``training/``. Call once the frames are written."""
    n = seq.frame_count
    every, forward, backward = range(1, n + 1), range(1, n), range(2, n + 1)
    links = [("frame_left", "clean", every, False), ("detailmap_flow_FW_left", "detail", forward, True),
             ("detailmap_flow_BW_left", "detail_backward", backward, True),
             ("rigidmap_FW_left", "rigid", forward, True), ("rigidmap_BW_left", "rigid", backward, True),
             ("skymap_left", "sky", every, True)]
    if seq.stereo:
        links += [("frame_right", "clean_right", every, False),
                  ("detailmap_disp1_left", "detail_disparity", every, True)]
    for product, source, frames, maps in links:
        for frame in frames:
            src = training(source, frame, ".png")
            if src.is_file():  # written when the recipe's outputs ask for it
                link_or_copy(src, spring.file(product, frame, ".png", maps=maps))
    K = seq.K("left")
    write_text(spring.folder / "cam_data" / "intrinsics.txt",
               _matrix_lines([[K[0, 0], K[1, 1], K[0, 2], K[1, 2]]] * n))
    world_to_camera = [np.linalg.inv(seq.camera_pose(i)).reshape(-1) for i in range(n)]
    write_text(spring.folder / "cam_data" / "extrinsics.txt", _matrix_lines(world_to_camera))
