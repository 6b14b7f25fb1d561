"""Natural-image statistics (blendgen/stats/natural.py) against analytic images, and `blendgen stats`
reading a plain folder of images and a YOLO set as references (files written with OpenCV)."""

from __future__ import annotations

import json
import math

import cv2
import numpy as np
import pytest
import yaml

from blendgen.conventions import srgb_to_linear
from blendgen.stats import compute_stats, natural
from blendgen.stats.natural import Box

SIDE = 256


def power_law_noise(alpha: float, seed: int, n: int = SIDE) -> np.ndarray:
    """A periodic grey image (float, 0..1, HxWx3) whose power spectrum is 1/f^alpha: Gaussian Fourier
    coefficients of amplitude f^(-alpha/2)."""
    rng = np.random.default_rng(seed)
    f = np.hypot(np.fft.fftfreq(n)[:, None], np.fft.fftfreq(n)[None, :])
    f[0, 0] = 1.0
    coefficients = (rng.normal(size=(n, n)) + 1j * rng.normal(size=(n, n))) * f ** (-alpha / 2)
    coefficients[0, 0] = 0.0
    image = np.real(np.fft.ifft2(coefficients))
    image = (image - image.min()) / (image.max() - image.min())
    return np.repeat(image[..., None], 3, axis=2)


@pytest.mark.parametrize("alpha", [2.0, 0.0])
def test_power_law_noise_has_its_spectrum_slope(alpha):
    # One 256² image's slope scatters by about 0.08 (each band bin's power is the mean of a few dozen
    # independent exponential draws); the mean log spectrum of 8 images by about 0.03, so 0.1 is ~3 sigma.
    # Floats in, so no 8-bit rounding adds a white floor to the steep spectrum.
    summary = natural.summarize(power_law_noise(alpha, seed) for seed in range(8))
    assert summary["frames"] == 8
    assert summary["spectrum_slope"] == pytest.approx(-alpha, abs=0.1)
    assert sum(summary["histograms"]["spectrum_slope"]["counts"]) == 8


def test_noise_estimator_recovers_the_sigma_of_added_gaussian_noise():
    # Immerkaer's mask cancels any sum of a function of x and a function of y: the smooth image adds nothing
    y, x = np.mgrid[0:240, 0:320].astype(np.float64)
    smooth = 120.0 + 50.0 * np.sin(x / 30.0) + 40.0 * np.cos(y / 25.0)
    assert natural.noise_sigma(smooth) == pytest.approx(0.0, abs=1e-3)
    rng = np.random.default_rng(3)
    for sigma in (1.0, 3.0, 8.0):
        noisy = smooth + rng.normal(0.0, sigma, smooth.shape)  # the estimate's spread: ~0.5 % at 76,000 px
        assert natural.noise_sigma(noisy) == pytest.approx(sigma, rel=0.03)
        frame = np.repeat((noisy / 255.0)[..., None], 3, axis=2)  # grey: luma = the value itself
        assert natural.summarize([frame])["noise_sigma_median"] == pytest.approx(sigma, rel=0.05, abs=0.13)


def blurred_step(sigma: float, lo: float = 40.0, hi: float = 200.0) -> np.ndarray:
    """A vertical step between two levels, blurred by a Gaussian of ``sigma`` px, off the pixel grid."""
    x = np.arange(200) - 100.3
    profile = lo + (hi - lo) * 0.5 * (1.0 + np.vectorize(math.erf)(x / (sigma * math.sqrt(2.0))))
    return np.repeat(profile[None, :], 120, axis=0)


def test_edge_width_of_a_blurred_step_grows_as_predicted():
    # 10-90 % of a Gaussian-blurred step: 2 * 1.2816 sigma (the normal quantile); below ~1 px the pixel
    # grid dominates, so the test starts at 1.5 px
    widths = []
    for sigma in (1.5, 2.0, 3.0, 4.0):
        measured = natural.edge_widths(blurred_step(sigma))
        assert measured.size >= 100  # one edge per row
        assert np.median(measured) == pytest.approx(2 * 1.2815516 * sigma, rel=0.05)
        widths.append(np.median(measured))
    assert widths == sorted(widths)
    grey = np.repeat((blurred_step(2.0) / 255.0)[..., None], 3, axis=2)
    assert natural.summarize([grey])["edge_width_median"] == pytest.approx(2 * 1.2815516 * 2.0, rel=0.05)
    assert natural.edge_widths(np.full((120, 200), 90.0)).size == 0  # no edge, no width


def test_ring_contrast_of_a_dark_square_on_a_bright_background():
    dark, bright = 50, 200
    frame = np.full((100, 120, 3), bright, np.uint8)
    frame[40:60, 30:50] = dark
    boxes = [Box(30, 40, 20, 20, "drone"), Box(100, 0, 20, 10, "bird")]  # the bird: a corner, plain background
    summary = natural.summarize([frame], [boxes])
    y_dark, y_bright = (float(srgb_to_linear(v / 255.0)) for v in (dark, bright))
    lstar = [116.0 * np.cbrt(v) - 16.0 for v in (y_dark, y_bright)]
    drone = summary["contrast"]["drone"]
    assert drone["boxes"] == 1
    weber = y_dark / y_bright - 1.0  # -0.85: within one 0.05 bin, and the median interpolates in it
    assert drone["weber_median"] == pytest.approx(weber, abs=0.05)
    assert drone["weber_peak_median"] == pytest.approx(weber, abs=0.05)
    assert drone["lstar_difference_median"] == pytest.approx(lstar[0] - lstar[1], abs=2.0)
    measured = natural.box_contrast(natural.linear_luminance(frame), natural.lstar(frame), boxes[0])
    assert measured["weber"] == pytest.approx(weber, rel=1e-6)
    assert measured["weber_peak"] == pytest.approx(weber, rel=1e-6)
    assert measured["lstar_difference"] == pytest.approx(lstar[0] - lstar[1], rel=1e-6)
    assert summary["contrast"]["bird"]["weber_median"] == pytest.approx(0.0, abs=0.05)
    # a ring cut by the frame's edge, and a box outside the frame
    assert natural.box_contrast(natural.linear_luminance(frame), natural.lstar(frame), Box(0, 0, 10, 10, "x"))
    assert natural.box_contrast(natural.linear_luminance(frame), natural.lstar(frame), Box(200, 0, 5, 5, "x")) is None


def test_distance_is_zero_to_itself_and_grows_with_difference():
    rng = np.random.default_rng(5)
    smooth = [0.4 + 0.2 * power_law_noise(2.0, seed, 128) for seed in range(4)]  # grey, 102..153 levels
    noisy = [f + rng.normal(0, 0.03, f.shape[:2])[..., None] for f in smooth]  # grey noise of 7.65 levels
    a, b = natural.summarize(smooth), natural.summarize(noisy)
    same = natural.distance(a, a)
    assert all(row["jsd"] in (None, 0.0) and row["difference"] in (None, 0.0) for row in same.values())
    apart = natural.distance(b, a)
    # texture counts as noise too: the noises add in quadrature (medians in 0.25 bins)
    assert b["noise_sigma_median"] == pytest.approx(math.hypot(a["noise_sigma_median"], 7.65), abs=0.3)
    assert apart["noise_sigma"]["difference"] > 5 and apart["noise_sigma"]["jsd"] == 1
    assert apart["spectrum_slope_of_mean"]["difference"] > 0.5  # white noise flattens the spectrum
    assert apart["spectrum_log10_power"]["difference"] > 0.1
    assert json.dumps(a, allow_nan=False) and json.dumps(apart, allow_nan=False)


def _image(seed: int, size=(64, 80)) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return cv2.GaussianBlur(rng.integers(0, 256, (*size, 3), dtype=np.uint8), (0, 0), 2)


def test_a_plain_folder_of_images_is_a_reference(tmp_path):
    folder = tmp_path / "photos"
    (folder / "day").mkdir(parents=True)
    (folder / "dusk" / "deep").mkdir(parents=True)
    (folder / ".hidden").mkdir()
    images = {"day/a.png": _image(1), "day/b.JPG": _image(2), "dusk/deep/c.jpeg": _image(3), ".hidden/d.png": _image(4)}
    for name, rgb in images.items():
        assert cv2.imwrite(str(folder / name), rgb[..., ::-1])
    (folder / "day" / "notes.txt").write_text("not an image")
    dataset = tmp_path / "ds"
    (dataset / "photos").mkdir(parents=True)
    assert cv2.imwrite(str(dataset / "photos" / "x.png"), _image(5)[..., ::-1])
    doc = compute_stats(dataset, [folder], natural_every=1)
    ours, ref = doc["datasets"]
    assert (ref["layout"], [s["name"] for s in ref["sequences"]]) == ("images", ["day", "dusk/deep"])
    assert ref["summary"]["frames"] == 3 and ref["natural"]["frames"] == 3
    assert sum(ref["histograms"]["luminance"]["counts"]) == 3 * 64 * 80
    assert sum(ref["natural"]["histograms"]["color_red"]["counts"]) == 3 * 64 * 80
    assert ref["natural"]["contrast"] == {} and ours["layout"] == "images"
    assert doc["comparisons"][0]["natural"]["color_red"]["jsd"] > 0


def test_a_yolo_set_is_a_reference_with_its_boxes(tmp_path):
    root = tmp_path / "real"
    (root / "images" / "test").mkdir(parents=True)
    (root / "labels" / "test").mkdir(parents=True)
    frame = np.full((80, 100, 3), 210, np.uint8)
    frame[30:40, 40:60] = 30  # a dark drone, its loose box three times its size
    assert cv2.imwrite(str(root / "images" / "test" / "f1.jpg"), frame[..., ::-1], [cv2.IMWRITE_JPEG_QUALITY, 100])
    assert cv2.imwrite(str(root / "images" / "test" / "f2.png"), frame[..., ::-1])
    (root / "labels" / "test" / "f1.txt").write_text("0 0.5 0.4375 0.6 0.375\n1 0.1 0.1 0.1 0.1\n")  # no f2 labels
    (root / "data.yaml").write_text(yaml.safe_dump({"train": "images/test", "val": "images/test",
                                                    "names": {0: "drone", 1: "bird"}}))
    dataset = tmp_path / "ds"
    (dataset / "x").mkdir(parents=True)
    assert cv2.imwrite(str(dataset / "x" / "a.png"), _image(1)[..., ::-1])
    for reference in (root, root / "data.yaml"):
        doc = compute_stats(dataset, [reference], natural_every=1)
        ref = doc["datasets"][1]
        assert (ref["name"], ref["layout"], [s["name"] for s in ref["sequences"]]) == ("real", "yolo", ["images/test"])
        contrast = ref["natural"]["contrast"]
        assert contrast["drone"]["boxes"] == contrast["bird"]["boxes"] == 1
        assert contrast["drone"]["weber_peak_median"] < -0.8  # its darkest pixels: the drone's
        assert -0.8 < contrast["drone"]["weber_median"] < -0.1  # diluted by the loose box
        assert contrast["bird"]["weber_median"] == pytest.approx(0.0, abs=0.05)
    (root / "labels" / "test" / "f1.txt").write_text("0 0.5 0.5\n")
    with pytest.raises(Exception, match=r"f1.txt:1: malformed YOLO label"):
        compute_stats(dataset, [root], natural_every=1)
