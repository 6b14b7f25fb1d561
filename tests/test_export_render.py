"""The exporters on a real Cycles render: every annotation format scores perfectly with its own evaluator."""

import json
import shutil

import cv2
import numpy as np
import pytest

from blendgen.export import export_dataset
from conftest import drone_ids
from evaluators import coco_self_ap, motmetrics_scores

pytestmark = pytest.mark.render


@pytest.fixture(scope="module")
def exported(tiny_render, tmp_path_factory):
    _, render_dir = tiny_render
    root = tmp_path_factory.mktemp("exported")
    shutil.copytree(render_dir, root / "renders" / "tiny")
    export_dataset(root, log=lambda _: None)
    return root


def test_coco_and_mot_ground_truth_score_perfectly(exported):
    labels = json.loads((exported / "training" / "objects" / "tiny.json").read_text())
    visible = [r for r in labels["objects"] if r["visible_pixels"] > 0]
    assert len(visible) >= 8  # most of the 3 drones x 4 frames are in view
    for iou_type in ("bbox", "segm"):
        gt, ap = coco_self_ap(exported / "annotations" / "coco_instances.json", iou_type)
        assert ap == pytest.approx(1.0)
    assert len(gt.getAnnIds()) == len(visible)
    mota, idf1, frames = motmetrics_scores(exported / "mot" / "blendgen-train" / "tiny" / "gt" / "gt.txt")
    assert (mota, idf1, frames) == (1.0, 1.0, labels["frame_count"])


def test_flo_files_equal_the_flow_tensors_and_masks_match_the_index_pass(exported, tiny_render):
    _, render_dir = tiny_render
    for frame in (1, 2, 3):
        flo = cv2.readOpticalFlow(str(exported / "training" / "flow" / "tiny" / f"frame_{frame:04d}.flo"))
        tensor = np.load(exported / "training" / "flow_npy" / "tiny" / f"frame_{frame:04d}.npy")
        np.testing.assert_array_equal(flo, tensor[..., :2])
        mask = cv2.imread(str(exported / "training" / "instance_masks" / "tiny" / f"frame_{frame:04d}.png"),
                          cv2.IMREAD_UNCHANGED)
        assert mask.dtype == np.uint16
        np.testing.assert_array_equal(mask, drone_ids(render_dir, frame))
