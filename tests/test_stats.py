"""blendgen stats on tiny hand-made datasets (flow written with cv2.writeOpticalFlow, images with cv2.imwrite)."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import cv2
import numpy as np
import pytest

from blendgen.formats.dpt import write_dpt
from blendgen.formats.flow_viz import FlowScale
from blendgen.stats import StatsError, compute_stats, main_stats
from conftest import blendgen
from blendgen.stats.collect import Accumulator, add_flow, add_image
from blendgen.stats.histograms import (
    BOX_AREA, DRONE_DISTANCE, FLOW_DIRECTION, FRACTION, HISTOGRAMS, VISIBLE_PER_FRAME, fitted_bins, jensen_shannon,
    wasserstein,
)
from blendgen.stats.report import write_report
from blendgen.stats.summary import histograms

W, H = 16, 12
PNG, JPEG = b"\x89PNG\r\n\x1a\n", b"\xff\xd8\xff"


def _flo(path: Path, flow: np.ndarray) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    assert cv2.writeOpticalFlow(str(path), flow.astype(np.float32))


def _png(path: Path, image: np.ndarray) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    assert cv2.imwrite(str(path), image)


def _constant_flow(u: float, v: float, w: int = W, h: int = H) -> np.ndarray:
    return np.dstack([np.full((h, w), u), np.full((h, w), v)])


def _box_mask(frame: int) -> np.ndarray:
    mask = np.zeros((H, W), np.uint16)
    mask[2:6, frame:frame + 4] = 1
    return mask


def make_blendgen(root: Path, sequences: dict[str, int], seed: int = 0) -> Path:
    """A tiny blendgen dataset: per sequence N frames of images, masks, depth, flow and labels."""
    rng = np.random.default_rng(seed)
    for s, (name, frames) in enumerate(sequences.items()):
        training = root / "training"
        records = []
        for f in range(1, frames + 1):
            frame = f"frame_{f:04d}"
            _png(training / "clean" / name / f"{frame}.png", rng.integers(0, 256, (H, W, 3), dtype=np.uint8))
            mask = _box_mask(f)
            _png(training / "instance_masks" / name / f"{frame}.png", mask)
            depth = np.where(mask > 0, 2.0 + f, np.inf).astype(np.float32)
            depth[-2:, :] = rng.uniform(0.5, 50.0, (2, W))
            write_dpt(training / "depth" / name / f"{frame}.dpt", depth)
            if f < frames:
                _flo(training / "flow" / name / f"{frame}.flo", rng.normal(0, 2 + s, (H, W, 2)))
            records.append({"frame": f, "id": 1, "name": "alpha", "visible_pixels": 16, "box": [f, 2, 4, 4],
                            "amodal_box": [f, 2, 4, 4], "truncation": 0.0, "occlusion": 0.1 * (f % 3),
                            "position": [0, 0, 2.0 + f], "distance": 2.0 + f, "azimuth": 0, "elevation": 0,
                            "velocity": [0, 0, 1], "relative_speed": 1.0})
            records.append({"frame": f, "id": 2, "name": "bravo", "visible_pixels": 0 if f % 2 else 2000,
                            "box": None if f % 2 else [0, 0, 50, 40], "amodal_box": None, "truncation": 1.0,
                            "occlusion": 1.0, "position": [5, 0, 9], "distance": 10.3, "azimuth": 30,
                            "elevation": 0, "velocity": [0, 0, 0], "relative_speed": 3.0})
        objects = {"sequence": name, "width": W, "height": H, "fps": 24, "frame_count": frames, "objects": records}
        (training / "objects").mkdir(parents=True, exist_ok=True)
        (training / "objects" / f"{name}.json").write_text(json.dumps(objects))
        metadata = {"scene": "field", "recipe": {"scene": {"kind": "field", "sun_elevation": 30 + s}}}
        (root / "renders" / name).mkdir(parents=True, exist_ok=True)
        (root / "renders" / name / "metadata.json").write_text(json.dumps(metadata))
    return root


def flow_only(root: Path, flows: list[np.ndarray]) -> Path:
    """A blendgen dataset holding only forward flow (one sequence)."""
    (root / "renders" / "seq").mkdir(parents=True)
    for f, flow in enumerate(flows, start=1):
        _flo(root / "training" / "flow" / "seq" / f"frame_{f:04d}.flo", flow)
    return root


def report_of(dataset: Path, out: Path, references=(), jobs: int = 1) -> dict:
    """Run the whole command (report files included) and load its stats.json."""
    assert main_stats(dataset, list(references), out, jobs=jobs) == 0
    return json.loads((out / "stats.json").read_text())


def test_constant_flow_fills_one_u_bin_and_one_v_bin(tmp_path):
    doc = compute_stats(flow_only(tmp_path / "ds", [_constant_flow(3.25, -1.75)] * 2), [])
    hist = doc["datasets"][0]["histograms"]
    n = 2 * W * H
    u, v = hist["flow_u"], hist["flow_v"]
    # 1-px bins centred on the integers: 3.25 lies in [2.5, 3.5) (bin 203), -1.75 in [-2.5, -1.5) (bin 198)
    assert u["counts"][203] == n and sum(u["counts"]) == n and u["edges"][203:205] == [2.5, 3.5]
    assert v["counts"][198] == n and sum(v["counts"]) == n and v["edges"][198:200] == [-2.5, -1.5]
    # on screen the flow points right and up: atan2(1.75, 3.25) = 28.3 degrees, in the 25-30 bin
    assert hist["flow_direction"]["counts"][5] == n
    assert doc["datasets"][0]["summary"]["flow_speed_mean"] == pytest.approx(math.hypot(3.25, 1.75), rel=1e-6)


def test_rotation_field_gives_uniform_direction_histogram():
    # a rotation about an off-lattice centre, cut to a disc, so every direction has as many pixels
    y, x = np.mgrid[0:201, 0:201] - np.array([100.21, 100.37])[:, None, None]
    flow = np.dstack([-y, x]) * 0.1
    inside = np.hypot(x, y) < 99
    flow[~inside] = np.nan
    acc = Accumulator()
    add_flow(acc, flow, None)
    counts = acc.hist["flow_direction"]
    moving = np.count_nonzero(inside & (np.hypot(x, y) * 0.1 >= 0.1))
    assert counts[0] == counts[-1] == 0 and counts.sum() == moving
    assert np.abs(counts[1:-1] / counts[1:-1].mean() - 1).max() < 0.1


def test_the_flow_colour_scale_of_the_stats_is_the_exporters_on_a_step():
    # speed 2 px/frame exactly (1.2, 1.6): in float32 it rounds onto the step 2, in float64 just above it
    flow = np.dstack([np.full((4, 5), 1.2, np.float32), np.full((4, 5), 1.6, np.float32)])
    exported = FlowScale()
    exported.add(flow)  # as export_sequence counts a frame
    acc = Accumulator()
    add_flow(acc, flow, None)
    assert acc.flow_scale.value() == exported.value() == 2.0


def test_constant_grey_image_is_one_luminance_bin(tmp_path):
    # by hand: 128/255 -> linear ((c + 0.055) / 1.055)^2.4 = 0.2159 = Y (grey) -> L* = 116 Y^(1/3) - 16 = 53.59
    linear = ((128 / 255 + 0.055) / 1.055) ** 2.4
    lstar = 116 * linear ** (1 / 3) - 16
    assert 53 < lstar < 54
    root = tmp_path / "ds"
    (root / "renders" / "seq").mkdir(parents=True)
    for f in (1, 2):
        _png(root / "training" / "clean" / "seq" / f"frame_{f:04d}.png", np.full((H, W, 3), 128, np.uint8))
    doc = compute_stats(root, [])
    lum = doc["datasets"][0]["histograms"]["luminance"]
    assert lum["counts"][53] == 2 * W * H and sum(lum["counts"]) == 2 * W * H and lum["edges"][53] == 53.0
    summary = doc["datasets"][0]["summary"]
    assert summary["luminance_mean"] == pytest.approx(lstar, abs=1e-9)
    assert 53 <= summary["luminance_p05"] <= summary["luminance_p95"] <= 54
    assert doc["datasets"][0]["histograms"]["image_gradient"]["counts"][0] == 2 * (W - 1) * (H - 1)


def test_drone_pixels_and_labels(tmp_path):
    root = make_blendgen(tmp_path / "ds", {"seq": 3})
    flow = _constant_flow(0.0, 0.0)
    flow[_box_mask(1) > 0] = (3.0, 4.0)  # drone moves 5 px/frame, background is still
    _flo(root / "training" / "flow" / "seq" / "frame_0001.flo", flow)
    (root / "training" / "flow" / "seq" / "frame_0002.flo").unlink()
    grey = np.full((H, W, 3), 20, np.uint8)
    grey[_box_mask(1) > 0] = 255
    _png(root / "training" / "clean" / "seq" / "frame_0001.png", grey)
    doc = compute_stats(root, [])
    entry = doc["datasets"][0]
    hist, summary = entry["histograms"], entry["summary"]
    assert hist["flow_speed_drone"]["counts"][10] == 16  # [5, 5.5)
    assert hist["flow_speed_background"]["counts"][0] == W * H - 16
    assert hist["luminance_drone"]["counts"][99] == 16  # white: L* = 100, the closed last bin
    assert hist["depth_drone"]["below"] == 0 and sum(hist["depth_drone"]["counts"]) == 3 * 16
    # alpha visible in 3/3 frames, bravo in frame 2 only (2000 px: medium)
    assert summary["annotations"] == 4 and summary["drones"] == 2
    assert (summary["coco_small"], summary["coco_medium"], summary["coco_large"]) == (3, 1, 0)
    assert hist["drones_visible_per_frame"]["counts"][1:3] == [2, 1]
    visible = {d["name"]: d["visible_share"] for d in entry["sequences"][0]["drones"]}
    assert visible == {"alpha": 1.0, "bravo": pytest.approx(1 / 3)}
    assert summary["scenes"] == ["field"] and summary["lighting"] == ["sun_elevation=30"]
    assert summary["drone_box_share_mean_percent"] == pytest.approx((3 * 16 + 2000) / 4 / (W * H) * 100)
    alpha, bravo = entry["sequences"][0]["drones"]
    assert (alpha["frames_visible"], alpha["visible_pixels"], alpha["box_smallest"], alpha["box_largest"]) == \
        (3, [16, 16], [4, 4], [4, 4])
    assert alpha["distance"] == [3.0, 5.0] and alpha["relative_speed"] == [1.0, 1.0]
    assert alpha["occlusion_mean"] == pytest.approx(0.1) and alpha["occlusion_max"] == pytest.approx(0.2)
    assert alpha["coco"] == {"small": 3, "medium": 0, "large": 0} and alpha["model"] is None
    assert (bravo["frames_visible"], bravo["box_largest"], bravo["coco"]["medium"]) == (1, [50, 40], 1)
    assert entry["sequences"][0]["frames_without_drones"] == []
    # plots follow the data: distances 3..10.3 m on fitted bins, the fixed 0-100 m ones stay for comparisons
    fitted = entry["fitted_histograms"]["drone_distance"]
    assert 2.5 < fitted["edges"][0] < 3 and 10.3 < fitted["edges"][-1] < 11 and sum(fitted["counts"]) == 4
    assert hist["drone_distance"]["edges"][0] == 0 and hist["drone_distance"]["edges"][-1] == 100


def test_warnings(tmp_path):
    root = make_blendgen(tmp_path / "ds", {"a": 3, "b": 3})
    labels_path = root / "training" / "objects" / "a.json"
    labels = json.loads(labels_path.read_text())
    for r in labels["objects"]:
        if r["frame"] == 3:
            r["visible_pixels"], r["box"] = 0, None
    labels_path.write_text(json.dumps(labels))
    _flo(root / "training" / "flow" / "a" / "frame_0001.flo", _constant_flow(300.0, 0.0))
    warnings = {w["check"]: w["message"] for w in compute_stats(root, [])["datasets"][0]["warnings"]}
    assert warnings["flow_beyond_bins"].startswith(f"{W * H} flow pixels (") and "200 px/frame" in warnings[
        "flow_beyond_bins"]
    assert f"flow u: {W * H} above 200.5 px/frame (" in warnings["values_beyond_bins"]
    assert warnings["frames_without_drones"] == "1 of 6 frames show no drone: a (frame 3)."
    assert warnings["one_scene"] == "All 2 sequences have the same scene (field)."
    assert "one_lighting" not in warnings and "coco_small" not in warnings  # 5 small, 2 medium


def test_fitted_bins():
    bins = fitted_bins([2.1, 6.8, 3.0], DRONE_DISTANCE)
    assert 1.8 < bins.lo < 2.1 and 6.8 < bins.hi < 7.1 and bins.n == 8
    assert bins.count([2.1, 6.8, 3.0])[[0, -1]].sum() == 0  # nothing below or above
    area = fitted_bins([10, 150], BOX_AREA)
    assert area.log and 5 < area.lo < 10 and 150 < area.hi < 300
    assert fitted_bins([3, 3], VISIBLE_PER_FRAME).edges().tolist() == [1.5, 2.5, 3.5, 4.5]
    assert (fitted_bins([0.0, 0.0], FRACTION).lo, fitted_bins([0.0, 0.0], FRACTION).hi) == (0.0, 1.0)
    assert fitted_bins([], DRONE_DISTANCE) == DRONE_DISTANCE


def test_birds_are_counted_per_class_and_not_as_drones(tmp_path):
    plain = compute_stats(make_blendgen(tmp_path / "plain", {"seq": 3}), [])["datasets"][0]
    root = make_blendgen(tmp_path / "mixed", {"seq": 3})
    labels = root / "training" / "objects" / "seq.json"
    doc = json.loads(labels.read_text())
    for f in (1, 2, 3):  # a bird in the mask's lower rows, 6 px, every frame (alpha: rows 2..5)
        mask_path = root / "training" / "instance_masks" / "seq" / f"frame_{f:04d}.png"
        mask = cv2.imread(str(mask_path), cv2.IMREAD_UNCHANGED)
        mask[8, 2:8] = 3
        _png(mask_path, mask)
        doc["objects"].append({**doc["objects"][0], "frame": f, "id": 3, "name": "gull", "class": "bird",
                               "visible_pixels": 6, "box": [2, 8, 6, 1], "distance": 20.0, "relative_speed": 5.0})
    labels.write_text(json.dumps(doc))
    stats = compute_stats(root, [])
    entry = stats["datasets"][0]
    summary = entry["summary"]
    drone_keys = ("annotations", "drones", "drone_distance_mean", "drone_box_share_mean_percent", "coco_small")
    assert {k: summary[k] for k in drone_keys} == {k: plain["summary"][k] for k in drone_keys}
    assert sum(entry["histograms"]["luminance_drone"]["counts"]) == 3 * 16  # bird pixels are not drone pixels
    bird = summary["classes"]["bird"]
    assert (bird["objects"], bird["annotations"], bird["coco_small"]) == (1, 3, 3)
    assert bird["distance_mean"] == 20.0 and bird["relative_speed_mean"] == 5.0
    assert bird["box_area_mean"] == 6 and bird["box_share_mean"] == pytest.approx(100 * 6 / (W * H))
    drone = summary["classes"]["drone"]
    assert (drone["objects"], drone["annotations"]) == (2, 4)
    assert drone["distance_mean"] == pytest.approx(summary["drone_distance_mean"])
    assert entry["sequences"][0]["classes"] == summary["classes"]
    assert [d["class"] for d in entry["sequences"][0]["drones"]] == ["drone", "drone", "bird"]
    write_report(stats, tmp_path / "report")
    page = (tmp_path / "report" / "report.html").read_text()
    classes = page.split("<h3>Object classes</h3>")[1].split("</table>")[0]
    rows = [re.findall(r"<td[^>]*>(.*?)</td>", row) for row in classes.split("<tr>")[2:]]
    assert [r[1:4] for r in rows] == [["bird", "1", "3"], ["drone", "2", "4"]]
    assert "<td>gull (3)</td>" in page and "(bird)</td>" in page  # the bird's row of the drones table


def make_sintel(root: Path, scenes: dict[str, int], seed: int = 1) -> Path:
    rng = np.random.default_rng(seed)
    for name, frames in scenes.items():
        for f in range(1, frames + 1):
            _png(root / "training" / "clean" / name / f"frame_{f:04d}.png",
                 rng.integers(0, 120, (H, W, 3), dtype=np.uint8))
            write_dpt(root / "training" / "depth" / name / f"frame_{f:04d}.dpt", rng.uniform(1, 100, (H, W)))
            if f < frames:
                _flo(root / "training" / "flow" / name / f"frame_{f:04d}.flo", rng.normal(0, 8, (H, W, 2)))
    return root


@pytest.fixture(scope="module")
def reports(tmp_path_factory):
    """A blendgen dataset with an MPI Sintel reference, reported with --jobs 1 and --jobs 2."""
    root = tmp_path_factory.mktemp("stats")
    dataset = make_blendgen(root / "ds", {"a": 3, "b": 2, "c": 4})
    sintel = make_sintel(root / "MPI-Sintel", {"alley_1": 3, "bamboo_2": 2})
    for jobs in (1, 2):
        report_of(dataset, root / f"jobs{jobs}", references=[sintel], jobs=jobs)
    return root


def test_sintel_reference_is_read_and_overlaid(reports):
    doc = json.loads((reports / "jobs1" / "stats.json").read_text())
    ours, ref = doc["datasets"]
    assert (ref["name"], ref["role"], ref["layout"]) == ("MPI-Sintel", "reference", "mpi-sintel")
    assert [s["name"] for s in ref["sequences"]] == ["alley_1", "bamboo_2"]
    assert sum(ref["histograms"]["flow_u"]["counts"]) == 3 * W * H
    assert ref["histograms"]["flow_u"]["edges"] == ours["histograms"]["flow_u"]["edges"]
    assert "depth" in ref["histograms"] and "drone_distance" not in ref["histograms"]
    assert any("drone statistics skipped" in note for note in ref["notes"])
    comparison = doc["comparisons"][0]
    for key in ("flow_u", "flow_speed", "flow_direction", "luminance", "depth", "image_gradient"):
        stat = comparison["statistics"][key]
        assert 0 < stat["jsd"] <= 1 and stat["emd"] > 0
    assert "drone_distance" not in comparison["statistics"]
    assert any("no data in MPI-Sintel" in note and "drone_distance" in note for note in comparison["notes"])
    page = (reports / "jobs1" / "report.html").read_text()
    images = re.findall(r'<img src="([^"]+)"', page)
    assert "MPI-Sintel" in page and "<script" not in page and len(images) >= 20
    for src in images:  # a self-contained folder: every image beside the page, a PNG or a JPEG photograph
        magic = JPEG if src.endswith("_image.jpg") else PNG
        assert not src.startswith(("/", "data:", "http")) and (reports / "jobs1" / src).read_bytes().startswith(magic)
    assert 'id="gallery-0-a"' in page and 'href="#gallery-0-a"' in page
    assert "None" not in page and "time_of_day" not in page and "sun_elevation" not in page
    assert "sun elevation 30°" in page


def test_jobs_give_identical_stats(reports):
    for name in ("stats.json", "report.html", "flow_speed.png", "gallery/b/frame_0002_masks.png"):
        assert (reports / "jobs1" / name).read_bytes() == (reports / "jobs2" / name).read_bytes()


def test_divergences():
    bins = HISTOGRAMS["flow_speed"]
    p, q = np.zeros(bins.n), np.zeros(bins.n)
    p[0], q[10] = 5, 7
    assert jensen_shannon(p, q) == 1.0 and jensen_shannon(p, p) == 0.0
    assert wasserstein(p, q, bins) == pytest.approx(5.0)  # 10 bins of 0.5 px
    p, q = np.zeros(FLOW_DIRECTION.n), np.zeros(FLOW_DIRECTION.n)
    p[0], q[-1] = 1, 1  # 2.5 and 357.5 degrees: 5 degrees apart around the circle
    assert wasserstein(p, q, FLOW_DIRECTION) == pytest.approx(5.0)
    assert jensen_shannon(p, np.zeros_like(p)) is None


def test_accumulation_is_streaming():
    acc = Accumulator()
    rng = np.random.default_rng(0)
    for _ in range(3):
        add_image(acc, rng.integers(0, 256, (H, W, 3), dtype=np.uint8), None)
    assert sum(histograms(acc)["luminance"]["counts"]) == 3 * W * H
    assert all(counts.shape == (HISTOGRAMS[k].n + 2,) for k, counts in acc.hist.items())


def _error(dataset: Path, references=(), **kwargs) -> str:
    with pytest.raises(StatsError) as info:
        main_stats(dataset, list(references), dataset.parent / "out", **kwargs)
    message = str(info.value)
    assert "\n" not in message
    return message


def test_empty_dataset(tmp_path):
    (tmp_path / "ds" / "training" / "objects").mkdir(parents=True)
    (tmp_path / "ds" / "training" / "flow" / "seq").mkdir(parents=True)
    message = _error(tmp_path / "ds")
    assert str(tmp_path / "ds") in message and "no frames found" in message


def test_malformed_files(tmp_path):
    root = flow_only(tmp_path / "ds", [_constant_flow(1, 1)])
    bad = root / "training" / "flow" / "seq" / "frame_0002.flo"
    bad.write_bytes(b"not a flow file")
    message = _error(root)
    assert str(bad) in message and ".flo" in message
    bad.unlink()
    (root / "training" / "flow" / "seq" / "0003.flo").write_bytes(b"")
    assert "frame_XXXX.flo" in _error(root)


def test_malformed_labels(tmp_path):
    root = make_blendgen(tmp_path / "ds", {"seq": 2})
    labels = root / "training" / "objects" / "seq.json"
    labels.write_text(json.dumps({"frame_count": 2, "width": W, "height": H, "objects": [{"frame": 1}]}))
    message = _error(root)
    assert str(labels) in message and "visible_pixels" in message


def test_unknown_reference_layout(tmp_path):
    dataset = flow_only(tmp_path / "ds", [_constant_flow(1, 1)])
    other = tmp_path / "other"
    (other / "images").mkdir(parents=True)
    message = _error(dataset, [other])
    assert str(other) in message and "unknown dataset layout" in message and "MPI Sintel" in message
    assert "not a directory" in _error(dataset, [tmp_path / "missing"])
    assert "unknown image pass" in _error(dataset, pass_name="albedo")


def test_command_reports_bad_input_in_one_line(tmp_path):
    result = blendgen("stats", tmp_path / "missing", "--reference", tmp_path, "--jobs", "2", check=False)
    assert result.returncode == 2
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith("blendgen: error: ") and "missing" in line
