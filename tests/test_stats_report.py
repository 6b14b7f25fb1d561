"""`blendgen stats` on a real rendered and exported dataset: the flow colour images share one scale per
sequence, the gallery shows blendgen's own masks and boxes, and report.html works in a real headless
Chromium (Debian's chromium and chromedriver, driven by Selenium) at 1280 px."""

from __future__ import annotations

import base64
import json
import os
import shutil
from pathlib import Path

import cv2
import numpy as np
import pytest

from blendgen.export import export_dataset
from blendgen.formats.flo import read_flo
from blendgen.formats.flow_viz import SCALE_FILE, FlowScale, flow_to_color
from blendgen.formats.masks import read_mask16, read_png_rgb
from blendgen.stats import main_stats
from blendgen.stats.gallery import PALETTE, TILE_WIDTH
from conftest import REPO

pytestmark = pytest.mark.render

CHROMIUM, CHROMEDRIVER = Path("/usr/bin/chromium"), Path("/usr/bin/chromedriver")
ARTIFACTS = REPO / "out" / "test-artifacts"  # git-ignored; the screenshot stays there after the run
WIDTH = 1280


@pytest.fixture(scope="module")
def dataset(tiny_render, tmp_path_factory):
    """The tiny render exported, and its report (tiny micro quads: every annotation COCO "small")."""
    _, render_dir = tiny_render
    root = tmp_path_factory.mktemp("report") / "tiny_dataset"
    shutil.copytree(render_dir, root / "renders" / "tiny")
    export_dataset(root, log=lambda _: None)
    assert main_stats(root, [], root / "stats") == 0
    return root


def test_flow_viz_uses_one_scale_per_sequence(dataset):
    flows = [read_flo(p) for p in sorted((dataset / "training" / "flow" / "tiny").glob("frame_*.flo"))]
    scale = FlowScale()
    for flow in flows:
        scale.add(flow)
    speeds = np.concatenate([np.hypot(f[..., 0], f[..., 1])[np.isfinite(f[..., 0])] for f in flows])
    expected = min(s for s in (1, 2, 5, 10, 20, 50, 100) if np.mean(speeds <= s) >= 0.99)
    viz = dataset / "training" / "flow_viz" / "tiny"
    assert json.loads((viz / SCALE_FILE).read_text())["scale_px_per_frame"] == scale.value() == expected
    for f, flow in enumerate(flows, start=1):
        np.testing.assert_array_equal(read_png_rgb(viz / f"frame_{f:04d}.png"), flow_to_color(flow, expected))
    doc = json.loads((dataset / "stats" / "stats.json").read_text())
    assert doc["datasets"][0]["sequences"][0]["flow_viz_scale_px"] == expected


def test_gallery_masks_and_boxes_are_the_datasets_own(dataset):
    labels = json.loads((dataset / "training" / "objects" / "tiny.json").read_text())
    ids = sorted({r["id"] for r in labels["objects"]})
    colors = {i: (255 * np.array(PALETTE(k)[:3])).astype(np.uint8) for k, i in enumerate(ids)}
    z = -(-TILE_WIDTH // labels["width"])  # 160-px frames are enlarged by a whole factor
    for frame in (1, 3, 4):  # first, middle, last
        mask = read_mask16(dataset / "training" / "instance_masks" / "tiny" / f"frame_{frame:04d}.png")
        tile = read_png_rgb(dataset / "stats" / "gallery" / "tiny" / f"frame_{frame:04d}_masks.png")
        assert tile.shape[:2] == (mask.shape[0] * z, mask.shape[1] * z)
        boxes = {r["id"]: r["box"] for r in labels["objects"] if r["frame"] == frame and r["visible_pixels"]}
        assert boxes
        outlines, pixels = {}, {}
        for drone, (x, y, w, h) in boxes.items():
            # the box line runs just outside the mask pixels: box edges are pixel edges
            outlines[drone] = np.zeros(tile.shape[:2], bool)
            outlines[drone][y * z - 1:(y + h) * z + 1, x * z - 1:(x + w) * z + 1] = True
            outlines[drone][y * z:(y + h) * z, x * z:(x + w) * z] = False
            pixels[drone] = np.kron(mask == drone, np.ones((z, z), bool))
        for drone in boxes:
            colored = np.all(tile == colors[drone], axis=-1)
            others = np.zeros(tile.shape[:2], bool)  # where another drone's box line or mask may lie on top
            for other in boxes:
                if other != drone:
                    others |= outlines[other] | pixels[other]
            assert np.all(colored[pixels[drone] & ~others]) and np.all(colored[outlines[drone] & ~others])
            assert not np.any(colored & ~pixels[drone] & ~outlines[drone])


def _unavailable(message: str) -> None:
    if os.environ.get("CI"):
        pytest.fail(message + ": CI must run this test")
    pytest.skip(message)


def _chrome(profile: Path):
    if not (CHROMIUM.exists() and CHROMEDRIVER.exists()):
        _unavailable("needs Debian's chromium and chromium-driver (apt-get install chromium chromium-driver)")
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        _unavailable("needs selenium (the test extra: pip install -e '.[test]')")

    options = webdriver.ChromeOptions()
    options.binary_location = str(CHROMIUM)  # both paths given: Selenium Manager downloads nothing
    for flag in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--hide-scrollbars", f"--user-data-dir={profile}", f"--window-size={WIDTH},900"):
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(executable_path=str(CHROMEDRIVER)), options=options)
    driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                           {"width": WIDTH, "height": 900, "deviceScaleFactor": 1, "mobile": False})
    return driver


PAGE_FACTS = """
const width = document.documentElement.clientWidth;
const wide = [...document.querySelectorAll('body *')].filter(e => {
  const box = e.getBoundingClientRect(); return box.width > width + 0.5 || box.right > width + 0.5;
}).map(e => e.tagName + (e.id ? '#' + e.id : '') + (e.className ? '.' + e.className : ''));
return {
  width: width, scrollWidth: document.documentElement.scrollWidth, height: document.documentElement.scrollHeight,
  wide: wide,
  images: [...document.images].map(i => [i.getAttribute('src'), i.complete && i.naturalWidth > 0]),
  contents: [...document.querySelectorAll('nav.contents a')].map(a => a.getAttribute('href')),
  missing: [...document.querySelectorAll('a[href^="#"]')].map(a => a.getAttribute('href'))
           .filter(h => !document.getElementById(h.slice(1))),
  gallery: document.querySelectorAll('#gallery img[src^="gallery/"]').length,
  warnings: [...document.querySelectorAll('#warnings li[data-check]')].map(li => li.dataset.check),
};
"""


def test_report_in_a_headless_browser(dataset, tmp_path):
    driver = _chrome(tmp_path / "profile")
    from selenium.webdriver.support.ui import WebDriverWait

    try:
        driver.get((dataset / "stats" / "report.html").as_uri())
        WebDriverWait(driver, 30).until(lambda d: d.execute_script(
            "return document.readyState === 'complete' && [...document.images].every(i => i.complete)"))
        facts = driver.execute_script(PAGE_FACTS)
        shot = driver.execute_cdp_cmd("Page.captureScreenshot", {
            "format": "png", "captureBeyondViewport": True,
            "clip": {"x": 0, "y": 0, "width": WIDTH, "height": facts["height"], "scale": 1}})
    finally:
        driver.quit()
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    screenshot = ARTIFACTS / "stats_report_1280.png"
    screenshot.write_bytes(base64.b64decode(shot["data"]))
    print(f"screenshot of the report at {WIDTH} px: {screenshot}")
    image = cv2.imread(str(screenshot))
    assert image.shape[1] == WIDTH and image.shape[0] == facts["height"]
    assert facts["width"] == WIDTH and facts["scrollWidth"] <= WIDTH and facts["wide"] == []
    assert facts["images"] and [src for src, loaded in facts["images"] if not loaded] == []
    assert len(facts["contents"]) >= 8 and facts["missing"] == []
    assert {"#warnings", "#gallery", "#summary", "#drones", "#natural"} <= set(facts["contents"])
    assert facts["gallery"] == 3 * 4 - 1 + 2  # 3 frames x 4 kinds, no flow for the last; the two legends
    assert "coco_small" in facts["warnings"]
