"""The final pass in the dataset: ``training/final*/`` from the motion-blurred renders
(``renders/<seq>/<view>/final_XXXX.png``), with the recipe's optional sensor effects.

Sensor effects are image post-processing, deterministic given the recipe's seed: a per-frame exposure
change (the same for both views of a stereo pair, which share one exposure), applied in linear light,
then Gaussian noise per pixel and channel in 8-bit levels.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from pathlib import Path

import numpy as np

from blendgen.conventions import final_name, linear_to_srgb, srgb_to_linear
from blendgen.export.files import place_rgb_png
from blendgen.export.source import RenderedSequence
from blendgen.formats.masks import read_png_rgb, write_png_rgb

FINAL_STREAM = 0xF1A1  # keeps these random numbers apart from the recipe seed's other uses


def exposure_stops(seed: int, frame: int, jitter: float) -> float:
    """The frame's exposure change in stops, uniform in [-jitter, jitter]."""
    return float(np.random.default_rng([seed, FINAL_STREAM, frame]).uniform(-jitter, jitter))


def sensor_image(rgb: np.ndarray, stops: float, noise: float, rng: np.random.Generator | None) -> np.ndarray:
    """8-bit sRGB ``rgb`` exposed by ``stops`` (in linear light) plus Gaussian noise of sigma ``noise`` levels."""
    levels = np.arange(256) / 255.0
    exposed = linear_to_srgb(np.clip(srgb_to_linear(levels) * 2.0 ** stops, 0.0, 1.0)) * 255.0
    image = exposed[rgb]
    if noise > 0:
        image = image + rng.normal(0.0, noise, image.shape)
    return np.clip(np.rint(image), 0, 255).astype(np.uint8)


def _write_final(src: Path, destinations: list[Path], stops: float, noise: float,
                 rng: np.random.Generator) -> None:
    """The view's final image into its first destination (hard-linked into the others)."""
    if stops == 0 and noise == 0:
        place_rgb_png(src, destinations[0])
    else:
        write_png_rgb(destinations[0], sensor_image(read_png_rgb(src), stops, noise, rng))
    for other in destinations[1:]:
        place_rgb_png(destinations[0], other)


def final_jobs(seq: RenderedSequence, frame: int, training: Callable[[str, int, str], Path]) -> list:
    """The writes of the frame's final-pass images (none when the final pass is off);
    ``training(product, frame, suffix)`` names a file under ``training/``."""
    final = seq.final
    if final is None:
        return []
    seed = seq.metadata["recipe"]["seed"]
    stops = exposure_stops(seed, frame, final["exposure_jitter"])
    products = {"left": ["final", "final_left"], "right": ["final_right"]} if seq.stereo else {"left": ["final"]}
    jobs = []
    for number, (view, names) in enumerate(products.items(), start=1):
        src = seq.directory / view / final_name(frame)  # RenderedSequence.load checked it is there
        # final/ and final_left/ get the same image: one noise draw per view
        rng = np.random.default_rng([seed, FINAL_STREAM, frame, number])
        jobs.append(partial(_write_final, src, [training(name, frame, ".png") for name in names], stops,
                            final["noise"], rng))
    return jobs
