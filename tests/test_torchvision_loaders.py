"""torchvision's flow and stereo loaders read a rendered dataset's ``torchvision/`` roots unchanged
(docs/output.md, "Loading with torchvision"): every sample of each against blendgen's own files, and
KITTI's disp_occ_1 against the depth of each pixel's surface point moved with its part (metadata poses).

Three sequences, in name order: a stereo one with a final pass, a flying camera and a wall behind the
drones; a stereo one with sky behind; a mono one. KITTI numbers their frames 1..N-1 across all three.
"""

import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from analytic import predicted_depth
from blendgen.conventions import frame_name
from blendgen.export.dataset import write_annotations
from blendgen.export.source import RenderedSequence
from blendgen.exr import read_passes
from blendgen.formats.dpt import read_dpt
from blendgen.formats.flo import read_flo
from blendgen.formats.kitti import read_kitti_flow
from blendgen.formats.masks import read_mask8, read_png_rgb
from blendgen.formats.pfm import read_pfm
from conftest import blendgen, loader, tiny_recipe, write_recipe

datasets = loader("torchvision.datasets")

pytestmark = pytest.mark.render

W, H = 96, 72
FRAMES = {"tva": 3, "tvb": 3, "tvc": 2}
STEREO = ["tva", "tvb"]
KITTI_FLOW_INDEX = [("tva", 1), ("tva", 2), ("tvb", 1), ("tvb", 2), ("tvc", 1)]
KITTI_STEREO_INDEX = [("tva", 1), ("tva", 2), ("tvb", 1), ("tvb", 2)]


@pytest.fixture(scope="module")
def root(tmp_path_factory):
    folder = tmp_path_factory.mktemp("torchvision")
    wall = {"shape": "plane", "size": [30, 20, 0], "position": [0, 6, 1.5], "rotation": [90, 0, 0],
            "texture": "noise"}
    near = {"fov": 60, "position": [0, -1.1, 1.5], "look_at": [0, 0, 1.5]}
    recipes = [
        tiny_recipe("tva", frames=3, resolution=[W, H], scene={"kind": "empty", "objects": [wall]},
                    camera={"fov": 60, "baseline": 0.12, "look_at": [0, 0, 1.5],
                            "flight": {"points": [[0, -1.2, 1.5], [0.2, -0.9, 1.55]], "smooth": False}},
                    render={"samples": 2, "final": {"enabled": True, "shutter": 0.5}}),
        tiny_recipe("tvb", frames=3, resolution=[W, H], camera={**near, "baseline": 0.12}),
        tiny_recipe("tvc", frames=2, resolution=[W, H], camera=near),
    ]
    blendgen("render", *(write_recipe(folder, r) for r in recipes), "-o", folder / "out")
    return folder / "out"


def canonical(root, product, seq, frame, suffix=".png"):
    return root / "training" / product / seq / f"{frame_name(frame)}{suffix}"


def sintel_sample(path):
    """(sequence, frame) of a Sintel-layout file path."""
    path = Path(path)
    return path.parent.name, int(path.stem.split("_")[1])


def assert_image(image, path):
    """A loaded PIL image equals the 8-bit RGB PNG at ``path``."""
    np.testing.assert_array_equal(np.asarray(image), read_png_rgb(path))


def test_sintel_reads_every_flow_pair_of_each_pass(root):
    tree = root / "torchvision" / "flow"
    for pass_name, passes in (("clean", ["clean"]), ("final", ["final"]), ("both", ["clean", "final"])):
        loader = datasets.Sintel(tree, split="train", pass_name=pass_name)
        expected = [(p, seq, t) for p in passes for seq in FRAMES if p == "clean" or seq == "tva"
                    for t in range(1, FRAMES[seq])]  # only tva has a final pass
        seen = []
        for i in range(len(loader)):
            img1, img2, flow = loader[i]
            first, second = map(Path, loader._image_list[i])
            seq, t = sintel_sample(first)
            p = first.parent.parent.name
            seen.append((p, seq, t))
            assert sintel_sample(second) == (seq, t + 1) and sintel_sample(loader._flow_list[i]) == (seq, t)
            assert os.path.samefile(first, canonical(root, p, seq, t))
            assert_image(img1, canonical(root, p, seq, t))
            assert_image(img2, canonical(root, p, seq, t + 1))
            assert flow.shape == (2, H, W)
            np.testing.assert_array_equal(flow.transpose(1, 2, 0), read_flo(canonical(root, "flow", seq, t, ".flo")))
        assert sorted(seen) == sorted(expected)


def test_sintel_stereo_reads_every_frame_with_disparity_and_stereo_masks(root):
    tree = root / "torchvision" / "stereo"
    loader = datasets.SintelStereo(tree, pass_name="clean")
    seen = []
    for i in range(len(loader)):
        left, right, disparity, valid = loader[i]
        seq, t = sintel_sample(loader._images[i][0])
        seen.append((seq, t))
        assert sintel_sample(loader._images[i][1]) == sintel_sample(loader._disparities[i][0]) == (seq, t)
        assert_image(left, canonical(root, "clean_left", seq, t))
        assert_image(right, canonical(root, "clean_right", seq, t))
        assert disparity.shape == (1, H, W) and valid.shape == (H, W)
        truth = read_pfm(canonical(root, "disparities_pfm", seq, t, ".pfm"))  # float32, 0 on the sky
        np.testing.assert_allclose(disparity[0], truth, atol=2**-14)
        assert (disparity[0][truth == 0] == 0).all() and (truth > 0).sum() > 50
        occluded = read_mask8(canonical(root, "occlusions_stereo", seq, t))
        out_of_frame = read_mask8(canonical(root, "outofframe", seq, t))
        np.testing.assert_array_equal(valid, ~occluded & ~out_of_frame)
    assert sorted(seen) == [(seq, t) for seq in STEREO for t in range(1, FRAMES[seq] + 1)]
    occluded = read_mask8(canonical(root, "occlusions_stereo", "tva", 1))
    assert occluded.sum() > 20  # the wall behind the drones is partly hidden from the right view
    # one stereo sequence has no final pass, and SintelStereo would pair the final images of the others
    # with the disparities of all: the layout has none
    for pass_name in ("final", "both"):
        with pytest.raises(FileNotFoundError):
            datasets.SintelStereo(tree, pass_name=pass_name)


def mapping(tree):
    """(sequence, frame) of each KITTI index, from the layout's train_mapping.txt."""
    lines = (tree / "train_mapping.txt").read_text().splitlines()
    return [(seq, int(t)) for seq, t in (line.split() for line in lines)]


def test_kitti_flow_reads_every_pair_numbered_across_sequences(root):
    tree = root / "torchvision" / "flow" / "KittiFlow"
    assert mapping(tree) == KITTI_FLOW_INDEX
    loader = datasets.KittiFlow(tree.parent, split="train")
    assert len(loader) == len(KITTI_FLOW_INDEX)
    for i, (seq, t) in enumerate(KITTI_FLOW_INDEX):
        img1, img2, flow, valid = loader[i]
        assert [Path(p).name for p in loader._image_list[i]] == [f"{i:06d}_10.png", f"{i:06d}_11.png"]
        assert_image(img1, canonical(root, "clean", seq, t))
        assert_image(img2, canonical(root, "clean", seq, t + 1))
        truth = read_flo(canonical(root, "flow", seq, t, ".flo"))
        known = np.isfinite(truth).all(axis=-1)
        assert flow.shape == (2, H, W) and known.all()  # the sky's flow is the camera's: known
        np.testing.assert_array_equal(valid, known)
        np.testing.assert_allclose(flow.transpose(1, 2, 0)[valid], truth[valid], atol=1 / 128)  # 1/64 px steps
        # flow_noc: the same flow, valid where the point is seen at t+1 (not occluded, not out of frame)
        noc, noc_valid = read_kitti_flow(tree / "training" / "flow_noc" / f"{i:06d}_10.png")
        unseen = read_mask8(canonical(root, "occlusions", seq, t))
        np.testing.assert_array_equal(noc_valid, known & ~unseen)
        np.testing.assert_array_equal(noc[noc_valid], flow.transpose(1, 2, 0)[noc_valid])
    assert read_mask8(canonical(root, "occlusions", "tva", 1)).sum() > 20


def test_kitti2015_reads_every_stereo_pair_and_disp_occ_1_is_the_next_frames_disparity(root):
    tree = root / "torchvision" / "stereo" / "Kitti2015"
    assert mapping(tree) == KITTI_STEREO_INDEX  # the mono sequence has no stereo layout
    loader = datasets.Kitti2015Stereo(tree.parent, split="train")
    assert len(loader) == len(KITTI_STEREO_INDEX)
    changed = 0
    for i, (seq, t) in enumerate(KITTI_STEREO_INDEX):
        left, right, disparity, _ = loader[i]
        assert [Path(p).name for p in loader._disparities[i]] == [f"{i:06d}_10.png"] * 2
        assert_image(left, canonical(root, "clean_left", seq, t))
        assert_image(right, canonical(root, "clean_right", seq, t))
        truth = read_pfm(canonical(root, "disparities_pfm", seq, t, ".pfm"))
        assert disparity.shape == (1, H, W)
        np.testing.assert_allclose(disparity[0], truth, atol=1 / 512)
        assert ((disparity[0] > 0) == (truth > 0)).all()
        # disp_occ_1: f B / Z' with Z' the depth at t+1 of each pixel's surface point moved with its part
        rendered = RenderedSequence.load(root / "renders" / seq)
        depth = read_dpt(canonical(root, "depth", seq, t, ".dpt"))
        objects = read_passes(rendered.exr("left", t)).index
        z = predicted_depth(rendered, depth, objects, t - 1, t)
        valid = np.isfinite(z) & (z > 0)
        focal_baseline = rendered.K()[0, 0] * rendered.metadata["baseline"]
        expected = np.where(valid, focal_baseline / np.where(valid, z, 1.0), 0.0)
        next_disparity = loader._read_disparity(loader._disparities[i][1])[0][0]
        assert ((next_disparity > 0) == valid).all()
        np.testing.assert_allclose(next_disparity, expected, atol=1 / 512 + 1e-5)  # boundary pixels included
        drone = objects > 0
        assert drone.sum() > 50
        changed += (np.abs(expected - truth)[drone] > 0.02).sum()
    assert changed > 50  # the drones and the flying camera change the disparity from t to t+1


def test_layouts_follow_the_exported_sequences(root, tmp_path):
    """Without the sequence that has no final pass the layouts drop its files and renumber KITTI, and
    SintelStereo's final pass is there."""
    copy = tmp_path / "copy"
    shutil.copytree(root, copy, symlinks=True)
    (copy / "training" / "objects" / "tvb.json").unlink()  # tvb no longer exported
    write_annotations(copy, log=lambda _: None)
    tree = copy / "torchvision"
    assert not [p for p in tree.rglob("*") if "tvb" in p.name]
    assert mapping(tree / "flow" / "KittiFlow") == [("tva", 1), ("tva", 2), ("tvc", 1)]
    assert len(datasets.KittiFlow(tree / "flow")) == 3
    assert sorted(p.name for p in (tree / "flow" / "KittiFlow" / "training" / "flow_occ").iterdir()) == \
        ["000000_10.png", "000001_10.png", "000002_10.png"]
    loader = datasets.SintelStereo(tree / "stereo", pass_name="final")
    assert len(loader) == FRAMES["tva"]
    for i in range(len(loader)):
        left, right, _, _ = loader[i]
        seq, t = sintel_sample(loader._images[i][0])
        assert_image(left, canonical(copy, "final_left", seq, t))
        assert_image(right, canonical(copy, "final_right", seq, t))
    # every file but the mappings is a hard link to training/ (the copy's links were made anew)
    training = {p.stat().st_ino for p in (copy / "training").rglob("*") if p.is_file()}
    linked = [p for p in tree.rglob("*") if p.is_file() and p.name != "train_mapping.txt"]
    assert len(linked) > 50 and all(p.stat().st_ino in training for p in linked)
