"""The final pass: motion-blurred RGB (plus sensor effects) while flow, depth and masks stay the clean pass's."""

import json
import shutil

import cv2
import numpy as np
import pytest

from blendgen.conventions import final_name, frame_name
from blendgen.export import export_dataset
from blendgen.export.final import exposure_stops, sensor_image
from conftest import blendgen, tiny_recipe, write_recipe

FACING_CAMERA = [90, 0, 0]


def _recipe(final):
    return tiny_recipe(
        name="blur", frames=3, resolution=[96, 72], render={"samples": 2, "final": final},
        scene={"kind": "empty", "objects": [{"shape": "plane", "size": [10, 8, 0], "position": [0, 3, 1.5],
                                             "rotation": FACING_CAMERA, "texture": "noise"}]},
        camera={"fov": 60, "baseline": 0.12, "position": [0, -2, 1.5], "look_at": [0, 0, 1.5]},
        drones=[{"name": "fast", "model": "large_quad", "rpm": 6000,
                 "flight": {"points": [[-0.6, 0, 1.5], [0.6, 0, 1.5]], "smooth": False}}])


def _render(folder, final):
    blendgen("render", write_recipe(folder, _recipe(final)), "-o", folder / "out")
    return folder / "out"


@pytest.fixture(scope="module")
def clean_and_final(tmp_path_factory):
    return (_render(tmp_path_factory.mktemp("clean"), {"enabled": False}),
            _render(tmp_path_factory.mktemp("final"), {"enabled": True, "shutter": 1.0}))


def _png(path):
    return cv2.imread(str(path), cv2.IMREAD_COLOR).astype(float)


@pytest.mark.render
def test_final_is_blurred_where_the_drone_moves_and_unchanged_elsewhere(clean_and_final):
    _, root = clean_and_final
    training = root / "training"
    for frame in (1, 2, 3):
        name = f"{frame_name(frame)}.png"
        clean, final = _png(training / "clean" / "blur" / name), _png(training / "final" / "blur" / name)
        drone = cv2.imread(str(training / "instance_masks" / "blur" / name), cv2.IMREAD_UNCHANGED) > 0
        near = cv2.dilate(drone.astype(np.uint8), np.ones((25, 25), np.uint8)) > 0  # blur stays within
        difference = np.abs(final - clean).mean(axis=-1)
        assert difference[drone].mean() > 10, frame
        assert difference[~near].mean() < 2, frame
        for view in ("left", "right"):  # Sintel's stereo layout holds the final pass too
            raw = root / "renders" / "blur" / view / final_name(frame)
            assert (_png(training / f"final_{view}" / "blur" / name) == _png(raw)).all()
    assert not (clean_and_final[0] / "training" / "final").exists()


@pytest.mark.render
def test_flow_depth_and_masks_are_the_clean_pass_ones(clean_and_final):
    clean_root, final_root = clean_and_final
    for product in ("flow", "flow_backward", "depth", "instance_masks", "disparities_pfm"):
        files = sorted((clean_root / "training" / product / "blur").iterdir())
        assert files, product
        for path in files:
            other = final_root / "training" / product / "blur" / path.name
            assert path.read_bytes() == other.read_bytes(), (product, path.name)


@pytest.mark.render
def test_sensor_effects_are_seeded_and_applied_on_export(clean_and_final, tmp_path):
    _, final_root = clean_and_final
    for run in ("a", "b"):  # the same renders with noise and exposure changes, exported twice
        shutil.copytree(final_root / "renders", tmp_path / run / "renders")
        meta_path = tmp_path / run / "renders" / "blur" / "metadata.json"
        meta = json.loads(meta_path.read_text())
        meta["recipe"]["render"]["final"].update(noise=3.0, exposure_jitter=0.5)
        meta_path.write_text(json.dumps(meta))
        export_dataset(tmp_path / run, log=lambda _: None)
    seed = meta["recipe"]["seed"]
    for frame in (1, 2, 3):
        name = f"{frame_name(frame)}.png"
        a, b = (_png(tmp_path / run / "training" / "final" / "blur" / name) for run in ("a", "b"))
        assert (a == b).all()
        raw = _png(final_root / "renders" / "blur" / "left" / final_name(frame))
        expected = sensor_image(raw.astype(np.uint8), exposure_stops(seed, frame, 0.5), 0.0, None)
        residual = a - expected
        unclipped = (expected > 20) & (expected < 235)
        assert abs(residual[unclipped].mean()) < 0.5 and residual[unclipped].std() == pytest.approx(3.0, rel=0.15)
        right = _png(tmp_path / "a" / "training" / "final_right" / "blur" / name)
        assert not (right == _png(final_root / "renders" / "blur" / "right" / final_name(frame))).all()


@pytest.mark.render
def test_stats_read_the_final_pass(clean_and_final):
    from blendgen.stats import compute_stats

    clean_root, final_root = clean_and_final
    final = compute_stats(final_root, [], "final")["datasets"][0]
    assert final["notes"] == [] and final["summary"]["luminance_mean"] > 0
    assert any("image" in note for note in compute_stats(clean_root, [], "final")["datasets"][0]["notes"])


def test_sensor_image_exposure_and_noise():
    grey = np.full((50, 50, 3), 128, np.uint8)  # sRGB 128 = linear 0.2158
    assert (sensor_image(grey, 0.0, 0.0, None) == grey).all()
    brighter = sensor_image(grey, 1.0, 0.0, None)  # one stop: linear 0.4317 = sRGB 175.5
    assert abs(int(brighter[0, 0, 0]) - 175) <= 1
    noisy = sensor_image(grey, 0.0, 4.0, np.random.default_rng(0)).astype(float)
    assert noisy.mean() == pytest.approx(128, abs=0.3) and noisy.std() == pytest.approx(4.0, rel=0.1)
    stops = [exposure_stops(7, frame, 0.3) for frame in range(1, 50)]
    assert max(map(abs, stops)) <= 0.3 and len(set(stops)) == len(stops)
    assert stops == [exposure_stops(7, frame, 0.3) for frame in range(1, 50)]
