"""The sensor model of the final pass (render.sensor, blendgen/export/sensor.py) against its documented
equations, JPEG and video compression, and one tiny real render of a grey card end to end."""

import copy
import json
import math
import shutil

import cv2
import numpy as np
import pytest
import yaml

from blendgen.batch import resolve_batch
from blendgen.conventions import intrinsics, srgb_to_linear
from blendgen.export import export_dataset
from blendgen.export import sensor as model
from blendgen.export.final import jpeg
from blendgen.export.source import ExportError
from blendgen.recipe import RecipeError, resolve_recipe
from blendgen.recipe.schema import SENSOR
from blendgen.recipe.validate import Context, check
from conftest import blendgen, tiny_recipe, write_recipe


def settings(**changes) -> dict:
    """The resolved sensor block with ``changes`` (validated as a recipe's)."""
    return check(SENSOR, {"enabled": True, **changes}, ("render", "sensor"), Context("test", {}, "."))


def linear(image: np.ndarray) -> np.ndarray:
    """An output image back in linear light."""
    top = 255.0 if image.dtype == np.uint8 else 65535.0
    return srgb_to_linear(image.astype(np.float64) / top)


K = intrinsics(160, 120, 100.0)
CARD = (200, 200, 3)


def test_noise_variance_follows_the_poisson_gaussian_model_on_flat_grey_cards():
    noise = {"full_well": 10000, "iso": 400, "read_noise": 5}
    sensor = settings(noise=noise, bit_depth=16)
    levels = [0.02, 0.05, 0.1, 0.2, 0.4, 0.7]
    means, variances = [], []
    for i, level in enumerate(levels):
        out = linear(model.sensor_image(np.full(CARD, level, np.float32), sensor, 0.0, None, K,
                                        np.random.default_rng(i)))
        means.append(out.mean())
        variances.append(out.var())
        assert out.mean() == pytest.approx(level, rel=2e-3)
        assert out.var() == pytest.approx(model.noise_variance(level, sensor["noise"]), rel=0.03)
    slope, intercept = np.polyfit(means, variances, 1)
    step = 4.0 / 10000  # gain / full well: linear level per electron
    assert slope == pytest.approx(step, rel=0.03) and intercept == pytest.approx((5 * step) ** 2, rel=0.15)
    higher = settings(noise={**noise, "iso": 1600}, bit_depth=16)  # 4x the gain: 4x the shot, 16x the read variance
    out = linear(model.sensor_image(np.full(CARD, 0.2, np.float32), higher, 0.0, None, K, np.random.default_rng(9)))
    assert out.var() == pytest.approx(0.2 * 4 * step + (5 * 4 * step) ** 2, rel=0.03)


def test_no_noise_gives_the_srgb_curve_exactly():
    ramp = np.linspace(0, 1, 160 * 120 * 3, dtype=np.float32).reshape(120, 160, 3)
    out8 = model.sensor_image(ramp, settings(), 0.0, None, K, np.random.default_rng(0))
    expected = np.rint(255 * np.where(ramp <= 0.0031308, ramp * 12.92, 1.055 * ramp.astype(np.float64) ** (1 / 2.4) - 0.055))
    assert out8.dtype == np.uint8 and np.abs(out8.astype(int) - expected).max() <= 1
    assert (np.abs(out8.astype(int) - expected) == 1).mean() < 0.01
    assert model.sensor_image(ramp, settings(bit_depth=16), 0.0, None, K, None).dtype == np.uint16


def test_vignetting_cos4_and_polynomial():
    flat = np.full((120, 160, 3), 0.5, np.float32)
    cos4 = model.falloff({"model": "cos4", "coefficients": [0, 0, 0]}, K, 160, 120)
    out = linear(model.sensor_image(flat, settings(bit_depth=16), 0.0, cos4, K, None))
    for x, y in [(79, 59), (0, 0), (159, 119), (159, 60), (30, 100)]:
        angle = math.atan(math.hypot(x - K[0, 2], y - K[1, 2]) / 100.0)  # the pixel ray's, f = 100 px
        assert out[y, x, 1] == pytest.approx(0.5 * math.cos(angle) ** 4, abs=2e-5)
    assert out[0, 0, 0] < 0.5 * 0.7  # corner of a 77 deg (diagonal) fov
    polynomial = model.falloff({"model": "polynomial", "coefficients": [-0.3, 0.05, -0.01]}, K, 160, 120)
    out = linear(model.sensor_image(flat, settings(bit_depth=16), 0.0, polynomial, K, None))
    for x, y in [(0, 0), (99, 60), (79, 59)]:  # r: distance from the principal point over the half diagonal
        r2 = ((x - K[0, 2]) ** 2 + (y - K[1, 2]) ** 2) / 100.0 ** 2
        assert out[y, x, 0] == pytest.approx(0.5 * (1 - 0.3 * r2 + 0.05 * r2 ** 2 - 0.01 * r2 ** 3), abs=2e-5)
    assert model.falloff({"model": "none", "coefficients": [0, 0, 0]}, K, 160, 120) is None


def test_chromatic_aberration_scales_red_and_blue_about_the_principal_point():
    dot = np.zeros((120, 160, 3), np.float32)
    dot[85:96, 125:136] = (cv2.getGaussianKernel(11, 2) @ cv2.getGaussianKernel(11, 2).T)[..., None] * 50  # at (130, 90)
    out = model.lens(dot, settings(chromatic_aberration=[0.02, -0.03]), None, K)
    ys, xs = np.mgrid[:120, :160]

    def centroid(channel):
        weights = out[..., channel]
        return np.array([(xs * weights).sum(), (ys * weights).sum()]) / weights.sum()

    centre, green = np.array([K[0, 2], K[1, 2]]), centroid(1)
    assert green == pytest.approx([130, 90], abs=1e-3)
    assert centroid(0) == pytest.approx(centre + 1.02 * (green - centre), abs=0.02)
    assert centroid(2) == pytest.approx(centre + 0.97 * (green - centre), abs=0.02)


def test_fixed_and_auto_exposure():
    sensor = settings(bit_depth=16)
    grey = np.full(CARD, 0.1, np.float32)
    assert linear(model.sensor_image(grey, sensor, 1.0, None, K, None)).mean() == pytest.approx(0.2, rel=1e-3)
    auto = settings(exposure={"mode": "auto", "speed": 0.25})["exposure"]
    meters = [0.05] * 5 + [0.6] * 30  # the camera turns to a bright sky at frame 6
    values = model.exposure_values(meters, auto)
    assert values[:5] == pytest.approx([math.log2(0.18 / 0.05)] * 5)  # converged from the first frame
    bright = math.log2(0.18 / 0.6)
    for n, value in enumerate(values[5:], start=1):  # the error shrinks by (1 - speed) per frame
        assert value - bright == pytest.approx((values[4] - bright) * 0.75 ** n, abs=1e-9)
    assert 0.6 * 2 ** values[-1] == pytest.approx(0.18, rel=0.01)  # the target reached
    assert model.exposure_values(meters, settings()["exposure"]) == [0.0] * 35
    clipped = model.exposure_values([1e-9], settings(exposure={"mode": "auto", "range": [-2, 3]})["exposure"])
    assert clipped == [3.0]


def test_a_bright_sky_makes_auto_exposure_darken_a_backlit_drone():
    frame = np.full((120, 160, 3), 0.8, np.float32)  # sky
    frame[50:70, 70:90] = 0.08  # the drone against it
    luminance = 0.8 * (1 - 400 / 19200) + 0.08 * 400 / 19200
    for metering, metered in (("mean", luminance), ("percentile", 0.8)):  # the median pixel is sky
        exposure = settings(exposure={"mode": "auto", "metering": metering, "percentile": 50})["exposure"]
        assert model.meter(frame, exposure) == pytest.approx(metered, rel=1e-4)
        ev = model.exposure_values([model.meter(frame, exposure)], exposure)[0]
        assert ev == pytest.approx(math.log2(0.18 / metered), rel=1e-4) and ev < -2
        assert 0.08 * 2 ** ev < 0.02  # a dark silhouette, not a mid-grey drone


def test_bloom_adds_the_light_above_the_threshold():
    image = np.zeros((120, 160, 3), np.float32)
    image[60, 80] = 10.0
    out = model.bloom(image, {"strength": 0.5, "threshold": 1.0, "radius": 0.02})
    assert (out - image).sum() == pytest.approx(3 * 0.5 * 9.0, rel=1e-3)
    assert out[60, 85, 0] > 0 and out[60, 80, 0] > 10
    assert model.bloom(image, {"strength": 0.0, "threshold": 1.0, "radius": 0.02}) is image


def test_white_balance_gains_and_colour_temperature():
    assert model.xy_of_temperature(2856) == pytest.approx((0.4476, 0.4074), abs=1e-3)  # CIE illuminant A
    assert model.temperature_gains(6500) == pytest.approx([1, 1, 1], abs=0.07)  # near D65 (off the locus)
    red, green, blue = model.temperature_gains(3200)  # tungsten: red lowered, blue raised
    assert red < 0.8 and green == 1 and blue > 1.5
    grey = np.full((10, 10, 3), 0.2, np.float32)
    out = model.white_balance(grey, {"gains": [2.0, 1.0, 0.5], "temperature": None})
    assert out[0, 0] == pytest.approx([0.4, 0.2, 0.1])
    assert settings(white_balance={"temperature": 3200})["white_balance"]["gains"] is None


def test_saturation_scales_the_colour_about_its_grey():
    pixels = np.array([[[0.2, 0.3, 0.6], [0.4, 0.4, 0.4], [0.9, 0.5, 0.1]]], np.float32)
    grey = pixels @ model.LUMINANCE
    out = model.saturate(pixels, 1.5)
    assert out[0, 1] == pytest.approx([0.4, 0.4, 0.4])  # a grey stays grey
    expected = np.clip(grey[..., None] + 1.5 * (pixels - grey[..., None]), 0, 1)
    assert out == pytest.approx(expected) and out[0, 2, 2] == 0.0  # clipped at 0
    assert (out @ model.LUMINANCE)[0, 0] == pytest.approx(grey[0, 0])  # unclipped: same luminance
    assert model.saturate(pixels, 0.0) == pytest.approx(np.repeat(grey[..., None], 3, axis=-1))
    assert model.saturate(pixels, 1.0) is pixels and settings()["saturation"] == 1.0


def test_same_seed_same_bytes():
    sensor = settings(noise={"full_well": 3000, "iso": 800}, chromatic_aberration=[0.01, -0.01],
                      bloom={"strength": 0.2}, white_balance={"temperature": 4000}, saturation=1.4)
    image = np.random.default_rng(3).uniform(0, 1.5, (120, 160, 3)).astype(np.float32)
    cos4 = model.falloff({"model": "cos4", "coefficients": [0, 0, 0]}, K, 160, 120)
    a, b, c = (model.sensor_image(image, sensor, 0.5, cos4, K, np.random.default_rng(s)) for s in (1, 1, 2))
    assert a.tobytes() == b.tobytes() and a.tobytes() != c.tobytes()


def test_jpeg_quality():
    image = (np.random.default_rng(0).uniform(0, 255, (72, 96, 3))).astype(np.uint8)
    image = cv2.GaussianBlur(image, (0, 0), 2)
    errors = [np.abs(jpeg(image, q).astype(int) - image).mean() for q in (30, 95)]
    assert errors[0] > errors[1] > 0 and jpeg(image, 30).shape == image.shape
    assert jpeg(image, 30).tobytes() == jpeg(image, 30).tobytes()


@pytest.mark.parametrize("codec", ["h264", "h265"])
def test_video_round_trip(tmp_path, codec):
    from blendgen.export.video import read_video, write_video

    rng = np.random.default_rng(0)
    frames = [cv2.GaussianBlur(rng.uniform(0, 255, (45, 63, 3)).astype(np.uint8), (0, 0), 2) for _ in range(7)]
    for name in ("a.mp4", "b.mp4"):
        write_video(tmp_path / name, frames, 29.97, codec, crf=18)
    assert (tmp_path / "a.mp4").read_bytes() == (tmp_path / "b.mp4").read_bytes()
    decoded = list(read_video(tmp_path / "a.mp4", (63, 45)))
    assert len(decoded) == 7 and all(d.shape == (45, 63, 3) for d in decoded)
    error = np.mean([np.abs(d.astype(int) - f).mean() for d, f in zip(decoded, frames)])
    assert 0 < error < 8
    write_video(tmp_path / "low.mp4", frames, 24, codec, crf=None, bitrate=20)
    low = list(read_video(tmp_path / "low.mp4", (63, 45)))
    assert np.mean([np.abs(d.astype(int) - f).mean() for d, f in zip(low, frames)]) > error


BASE = {"name": "doc", "drones": [{"name": "alpha", "flight": {"points": [[0, 4, 1.5], [1, 3, 1.5]]}}]}


@pytest.mark.parametrize("render, message", [
    ({"sensor": {"enabled": True}}, "render.sensor.enabled: expected render.final.enabled true"),
    ({"final": {"enabled": True, "noise": 2}, "sensor": {"enabled": True}}, "render.final.noise: expected 0"),
    ({"sensor": {"bit_depth": 12}}, "render.sensor.bit_depth: expected 8 or 16, got 12"),
    ({"sensor": {"bit_depth": 16, "compression": {"codec": "jpeg"}}}, "render.sensor.bit_depth: expected 8"),
    ({"sensor": {"compression": {"codec": "h264", "crf": 20, "bitrate": 900}}}, "compression.bitrate: expected only"),
    ({"sensor": {"compression": {"codec": "av1"}}}, "render.sensor.compression.codec: expected one of"),
    ({"sensor": {"exposure": {"range": [2, -2]}}}, "render.sensor.exposure.range: expected [min, max]"),
    ({"sensor": {"vignetting": {"model": "polynomial", "coefficients": [-2, 0, 0]}}}, "vignetting.coefficients"),
    ({"sensor": {"white_balance": {"temperature": 1000}}}, "temperature: expected a number in [1667, 25000]"),
    ({"sensor": {"noise": {"ful_well": 100}}}, "did you mean 'full_well'"),
])
def test_bad_sensor_keys_are_one_line_errors(tmp_path, render, message):
    recipe = {**copy.deepcopy(BASE), "render": render}
    with pytest.raises(RecipeError) as error:
        resolve_recipe(recipe, tmp_path / "r.yaml", {})
    assert message in str(error.value) and "\n" not in str(error.value)


def test_sensor_keys_are_drawn_in_batches(tmp_path):
    batch = {**copy.deepcopy(BASE), "render": {"final": {"enabled": True}, "sensor": {
        "enabled": True, "noise": {"full_well": {"range": [1000, 20000]}, "iso": {"choice": [100, 800, 3200]}},
        "exposure": {"mode": {"choice": ["fixed", "auto"]}, "ev": {"range": [-1.0, 1.0]}},
        "compression": {"codec": {"choice": ["none", "jpeg", "h264"]}, "quality": {"range": [40, 95]}}}}}
    (tmp_path / "batch.yaml").write_text(yaml.safe_dump(batch))
    sensors = [resolved["render"]["sensor"] for _, resolved in resolve_batch(tmp_path / "batch.yaml", 8, 1)]
    assert len({s["noise"]["full_well"] for s in sensors}) == 8 and {s["noise"]["iso"] for s in sensors} <= {100, 800, 3200}
    assert all(40 <= s["compression"]["quality"] <= 95 for s in sensors)


# A grey card filling the view of the empty scene, a drone crossing in front of it.
GREY_CARD = {"kind": "empty", "objects": [{"shape": "plane", "size": [10, 8, 0], "position": [0, 3, 1.5],
                                           "rotation": [90, 0, 0], "texture": "none", "color": [0.5, 0.5, 0.5]}]}


@pytest.fixture(scope="module")
def grey_card(tmp_path_factory):
    folder = tmp_path_factory.mktemp("sensor")
    recipe = tiny_recipe(name="card", frames=3, resolution=[64, 48], scene=GREY_CARD,
                         render={"samples": 16, "final": {"enabled": True, "shutter": 0.5},
                                 "sensor": {"enabled": True, "defocus": {"f_number": 2, "focus_distance": 5}}})
    blendgen("render", write_recipe(folder, recipe), "-o", folder / "out", "--no-export")
    return folder / "out"


def _export(source, root, sensor: dict, preview: bool = False, command: bool = False):
    """The grey card's renders exported into ``root`` with ``sensor`` (by `blendgen export` with ``command``)."""
    shutil.copytree(source / "renders", root / "renders")
    meta_path = root / "renders" / "card" / "metadata.json"
    meta = json.loads(meta_path.read_text())
    meta["recipe"]["render"]["sensor"] = settings(**sensor)
    meta["recipe"]["outputs"]["preview"] = preview
    meta_path.write_text(json.dumps(meta))
    if command:
        blendgen("export", root)
    else:
        export_dataset(root, log=lambda _: None)
    return meta


def _frames(root, product="final"):
    return [cv2.imread(str(p), cv2.IMREAD_UNCHANGED)[..., ::-1]
            for p in sorted((root / "training" / product / "card").glob("frame_*.png"))]


@pytest.mark.render
def test_grey_card_render_noise_follows_the_model(grey_card, tmp_path):
    from blendgen.export.final import read_linear

    noise = {"full_well": 4000, "iso": 800, "read_noise": 4}
    meta = _export(grey_card, tmp_path / "a", {"noise": noise, "bit_depth": 16, "exposure": {"ev": 0.5}})
    assert (tmp_path / "a" / "renders" / "card" / "left" / "final_0001.exr").is_file()
    for frame, image in enumerate(_frames(tmp_path / "a"), start=1):
        card = (slice(2, 12), slice(2, 62))  # the top rows: only the grey card (the drones fly lower)
        rendered = read_linear(tmp_path / "a" / "renders" / "card" / "left" / f"final_{frame:04d}.exr")[card]
        rendered = rendered * 2 ** 0.5
        out = linear(image)[card]
        assert image.dtype == np.uint16 and out.mean() == pytest.approx(rendered.mean(), rel=0.01)
        expected = model.noise_variance(rendered, meta["recipe"]["render"]["sensor"]["noise"]).mean() + rendered.var()
        assert out.var() == pytest.approx(expected, rel=0.2)
    for product in ("clean", "flow", "instance_masks", "depth"):  # the labels are the ideal image's
        assert (tmp_path / "a" / "training" / product / "card").is_dir()


@pytest.mark.render
def test_grey_card_video_is_decoded_into_the_final_frames(grey_card, tmp_path):
    from blendgen.export.video import read_video

    sensor = {"noise": {"full_well": 20000}, "exposure": {"mode": "auto"}, "vignetting": {"model": "cos4"},
              "compression": {"codec": "h264", "crf": 30}}
    for run in ("a", "b"):  # two runs of `blendgen export`: same renders, same bytes
        _export(grey_card, tmp_path / run, sensor, command=True)
    a, b = _frames(tmp_path / "a"), _frames(tmp_path / "b")
    assert len(a) == 3 and all(f.shape == (48, 64, 3) and f.dtype == np.uint8 for f in a)
    assert all(x.tobytes() == y.tobytes() for x, y in zip(a, b))
    for video, product in (("final.mp4", "final"), ("final_right.mp4", "final_right")):
        path = tmp_path / "a" / "video" / "card" / video
        assert path.read_bytes() == (tmp_path / "b" / "video" / "card" / video).read_bytes()
        decoded = list(read_video(path, (64, 48)))  # the kept MP4 holds exactly the frames training reads
        assert [f.tobytes() for f in decoded] == [f.tobytes() for f in _frames(tmp_path / "a", product)]
    left = _frames(tmp_path / "a", "final_left")
    assert all(x.tobytes() == y.tobytes() for x, y in zip(a, left))
    auto = linear(a[1])[2:12].mean()  # auto exposure brings the card's mean towards 0.18
    assert 0.1 < auto < 0.3


@pytest.mark.render
def test_exports_ahead_and_resumed_write_only_their_frames_and_the_bytes_of_one_export(grey_card, tmp_path):
    from blendgen.export.sequence import export_sequence
    from conftest import compared_files

    sensor = {"exposure": {"mode": "auto", "speed": 0.5}, "compression": {"codec": "h264", "crf": 30}}
    _export(grey_card, tmp_path / "whole", sensor, preview=True)
    _export(grey_card, tmp_path / "killed", sensor, preview=True)
    root, states = tmp_path / "killed", {}
    renders = root / "renders" / "card"
    (renders / "left" / "frame_0003.exr").unlink()  # frame 1 is exported ahead of frame 3's render
    with pytest.raises(ExportError, match="frame_0003.exr: missing"):
        export_sequence(renders, root, log=lambda _: None)

    def record(frame, seconds, exported):
        states[frame] = json.loads(json.dumps(exported.state))  # as the manifest keeps it
        if frame == 2:
            raise KeyboardInterrupt  # killed, frame 3's writes on their way

    export_sequence(renders, root, log=lambda _: None, on_frame=record, frames=(1, 1))
    assert set(states) == {1} and "meter" in states[1]
    shutil.copy(grey_card / "renders" / "card" / "left" / "frame_0003.exr", renders / "left")  # rendered now
    depth = (root / "training" / "depth" / "card" / "frame_0001.dpt").stat().st_ino
    with pytest.raises(KeyboardInterrupt):
        export_sequence(renders, root, log=lambda _: None, done=dict(states), on_frame=record)
    assert set(states) == {1, 2}
    again = []
    export_sequence(renders, root, log=lambda _: None, done=states,
                    on_frame=lambda frame, seconds, exported: again.append(frame))
    assert again == [3] and (root / "training" / "depth" / "card" / "frame_0001.dpt").stat().st_ino == depth
    assert compared_files(root) == compared_files(tmp_path / "whole")  # auto exposure, videos and all


@pytest.mark.render
def test_preview_video_and_its_link_in_the_report(grey_card, tmp_path):
    from blendgen.export.video import read_video
    from blendgen.stats import compute_stats
    from blendgen.stats.report import write_report

    root = tmp_path / "a"
    _export(grey_card, root, {"compression": {"codec": "jpeg", "quality": 50}}, preview=True)
    preview = list(read_video(root / "video" / "card" / "preview.mp4"))
    assert len(preview) == 3 and preview[0].shape == (48, 4 * 64, 3)
    final = _frames(root)[0].astype(int)  # the first tile is the final image (the codec's own losses aside)
    assert np.abs(preview[0][:, :64].astype(int) - final).mean() < 6
    assert np.abs(preview[0][:, 64:128].astype(int) - final).mean() > 6  # then the flow colours
    write_report(compute_stats(root, [], "final"), root / "stats")
    assert 'href="../video/card/preview.mp4"' in (root / "stats" / "report.html").read_text()
    _export(grey_card, tmp_path / "b", {})  # outputs.preview is opt-in
    assert not (tmp_path / "b" / "video").exists()
