"""The camera model of the final images (``render.sensor``): pure NumPy/OpenCV, in the documented order.

Linear light (Rec. 709 primaries, 1 = the sensor's saturation after exposure) goes through:

1. lens: vignetting (a falloff map), lateral chromatic aberration (red and blue scaled about the
   principal point relative to green);
2. exposure: times 2^EV (fixed, or from the auto-exposure controller, ``exposure_values``);
3. bloom: light above a threshold spread by a Gaussian and added;
4. sensor: Poisson shot noise of the electrons collected plus Gaussian read noise, clipped at saturation;
5. white balance: per-channel gains (digital, after the sensor), clipped at 1;
6. saturation: the colour's distance from its grey (same luminance) scaled, clipped to [0, 1];
7. the sRGB transfer curve, then rounding to 8 or 16 bits.

Noise model (docs/recipe.md, "Sensor"): with gain g = iso / 100, full well F and read noise r electrons, a
linear level x collects x F / g electrons; the output level x' = (Poisson(x F / g) + Normal(0, r)) g / F has
mean x and variance  x g / F + (r g / F)^2.
"""

from __future__ import annotations

import math
from functools import lru_cache

import cv2
import numpy as np

from blendgen.conventions import linear_to_srgb

LUMINANCE = np.array([0.2126, 0.7152, 0.0722], np.float32)  # Rec. 709 weights of linear R, G, B
METER_STEP = 4  # px: auto exposure meters every 4th pixel of every 4th row


def falloff(vignetting: dict, K: np.ndarray, width: int, height: int) -> np.ndarray | None:
    """(H,W) float32 relative illumination, or None without vignetting: cos^4 of each pixel ray's angle
    to the optical axis (the pinhole's natural falloff), or 1 + a1 r^2 + a2 r^4 + a3 r^6 with r the
    distance from the principal point over the half diagonal."""
    if vignetting["model"] == "none":
        return None
    x = np.arange(width, dtype=np.float32) - np.float32(K[0, 2])
    y = np.arange(height, dtype=np.float32)[:, None] - np.float32(K[1, 2])
    if vignetting["model"] == "cos4":
        return (1.0 / (1.0 + (x * x + y * y) / np.float32(K[0, 0] * K[1, 1]))) ** 2  # cos^2 = 1 / (1 + tan^2)
    r2 = (x * x + y * y) / np.float32((width * width + height * height) / 4.0)
    a1, a2, a3 = vignetting["coefficients"]
    return (1.0 + r2 * (a1 + r2 * (a2 + r2 * a3))).astype(np.float32)


def _scaled(channel: np.ndarray, scale: float, centre: tuple[float, float]) -> np.ndarray:
    """``channel`` magnified by ``scale`` about ``centre`` (bilinear, edges repeated)."""
    cx, cy = centre
    inverse = np.array([[1 / scale, 0, cx * (1 - 1 / scale)], [0, 1 / scale, cy * (1 - 1 / scale)]])
    return cv2.warpAffine(channel, inverse, channel.shape[::-1], flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                          borderMode=cv2.BORDER_REPLICATE)


def lens(rgb: np.ndarray, sensor: dict, falloff_map: np.ndarray | None, K: np.ndarray) -> np.ndarray:
    """Stage 1: vignetting and lateral chromatic aberration."""
    if falloff_map is not None:
        rgb = rgb * falloff_map[..., None]
    red, blue = sensor["chromatic_aberration"]
    if red or blue:
        rgb = rgb.copy()
        for channel, shift in ((0, red), (2, blue)):
            if shift:
                rgb[..., channel] = _scaled(np.ascontiguousarray(rgb[..., channel]), 1 + shift, (K[0, 2], K[1, 2]))
    return rgb


def meter(rgb: np.ndarray, exposure: dict) -> float:
    """The luminance statistic auto exposure aims at ``target``: mean or percentile, every METER_STEP px."""
    luminance = rgb[::METER_STEP, ::METER_STEP] @ LUMINANCE
    if exposure["metering"] == "mean":
        return float(luminance.mean())
    return float(np.percentile(luminance, exposure["percentile"]))


def exposure_values(meters: list[float], exposure: dict) -> list[float]:
    """Each frame's EV. Fixed: ``ev``. Auto: the ideal EV of frame t, e_t = log2(target / meter_t) + ev,
    clipped to ``range``, is approached by a first-order controller: EV_1 = e_1 (a camera that was running
    before the sequence), EV_t = EV_(t-1) + speed (e_t - EV_(t-1)); after a step change of the scene the
    error shrinks by (1 - speed) per frame."""
    if exposure["mode"] == "fixed":
        return [exposure["ev"]] * len(meters)
    low, high = exposure["range"]
    values: list[float] = []
    for metered in meters:
        ideal = min(max(math.log2(exposure["target"] / max(metered, 1e-12)) + exposure["ev"], low), high)
        values.append(ideal if not values else values[-1] + exposure["speed"] * (ideal - values[-1]))
    return values


def bloom(rgb: np.ndarray, settings: dict) -> np.ndarray:
    """Stage 3: the light above ``threshold``, blurred by a Gaussian of sigma ``radius`` x width, times
    ``strength``, added."""
    if settings["strength"] == 0:
        return rgb
    excess = np.maximum(rgb - np.float32(settings["threshold"]), 0.0)
    sigma = settings["radius"] * rgb.shape[1]
    return rgb + np.float32(settings["strength"]) * cv2.GaussianBlur(excess, (0, 0), sigma,
                                                                     borderType=cv2.BORDER_REFLECT)


def noise_variance(x, noise: dict):
    """The documented variance of the sensor's output at linear level ``x`` (0 without noise)."""
    if noise["full_well"] is None:
        return 0.0 * x
    step = noise["iso"] / 100.0 / noise["full_well"]  # linear level per electron
    return x * step + (noise["read_noise"] * step) ** 2


def sense(rgb: np.ndarray, noise: dict, rng: np.random.Generator) -> np.ndarray:
    """Stage 4: Poisson-Gaussian noise in electrons, then saturation."""
    if noise["full_well"] is not None:
        step = noise["iso"] / 100.0 / noise["full_well"]
        electrons = rng.poisson(np.maximum(rgb, 0.0) / step).astype(np.float32)
        electrons += rng.normal(0.0, noise["read_noise"], rgb.shape).astype(np.float32)
        rgb = electrons * np.float32(step)
    return np.clip(rgb, 0.0, 1.0)


def xy_of_temperature(kelvin: float) -> tuple[float, float]:
    """CIE 1931 chromaticity of a Planckian radiator at 1667..25000 K (Kim et al. 2002's cubic fits)."""
    t = kelvin
    if t <= 4000:
        x = -0.2661239e9 / t**3 - 0.2343589e6 / t**2 + 0.8776956e3 / t + 0.179910
    else:
        x = -3.0258469e9 / t**3 + 2.1070379e6 / t**2 + 0.2226347e3 / t + 0.240390
    if t <= 2222:
        y = -1.1063814 * x**3 - 1.34811020 * x**2 + 2.18555832 * x - 0.20219683
    elif t <= 4000:
        y = -0.9549476 * x**3 - 1.37418593 * x**2 + 2.09137015 * x - 0.16748867
    else:
        y = 3.0817580 * x**3 - 5.87338670 * x**2 + 3.75112997 * x - 0.37001483
    return x, y


XYZ_TO_RGB = np.array([[3.2404542, -1.5371385, -0.4985314], [-0.9692660, 1.8760108, 0.0415560],
                       [0.0556434, -0.2040259, 1.0572252]])  # CIE XYZ -> linear Rec. 709 (D65 white)


def temperature_gains(kelvin: float) -> list[float]:
    """White-balance gains of a camera set to ``kelvin``: they map that light's colour to the sRGB white
    (D65), green gain 1. Below 6500 K red is lowered and blue raised; under daylight such a camera looks blue."""
    x, y = xy_of_temperature(kelvin)
    white = XYZ_TO_RGB @ np.array([x / y, 1.0, (1 - x - y) / y])
    gains = white[1] / white
    return [float(g) for g in gains]


def white_balance(rgb: np.ndarray, settings: dict) -> np.ndarray:
    """Stage 5: per-channel gains (from ``temperature`` when given), clipped at 1."""
    gains = settings["gains"] if settings["gains"] is not None else temperature_gains(settings["temperature"])
    if gains == [1.0, 1.0, 1.0]:
        return rgb
    return np.minimum(rgb * np.asarray(gains, np.float32), 1.0)


def saturate(rgb: np.ndarray, saturation: float) -> np.ndarray:
    """Stage 6: Y + saturation (rgb - Y), Y the pixel's luminance (a camera's picture style: most
    consumer and surveillance cameras render colours more saturated than the scene), clipped to [0, 1]."""
    if saturation == 1.0:
        return rgb
    grey = (rgb @ LUMINANCE)[..., None]
    return np.clip(grey + np.float32(saturation) * (rgb - grey), 0.0, 1.0)


@lru_cache(maxsize=1)
def _srgb8() -> np.ndarray:
    """8-bit sRGB codes of 2^16 + 1 evenly spaced linear levels (within 0.05 of a code everywhere)."""
    return np.rint(linear_to_srgb(np.linspace(0.0, 1.0, 65537)) * 255).astype(np.uint8)


def encode(rgb: np.ndarray, bit_depth: int) -> np.ndarray:
    """Stage 7: the sRGB transfer curve, rounded to ``bit_depth`` bits (uint8 or uint16)."""
    rgb = np.clip(rgb, 0.0, 1.0)
    if bit_depth == 8:
        return _srgb8()[np.rint(rgb * 65536).astype(np.intp)]
    return np.rint(linear_to_srgb(rgb) * 65535).astype(np.uint16)


def sensor_image(linear: np.ndarray, sensor: dict, ev: float, falloff_map: np.ndarray | None, K: np.ndarray,
                 rng: np.random.Generator) -> np.ndarray:
    """Stages 1 to 7 of one view's linear image (H,W,3) at exposure ``ev``: uint8 or uint16 sRGB."""
    rgb = lens(linear.astype(np.float32, copy=False), sensor, falloff_map, K)
    rgb = bloom(rgb * np.float32(2.0 ** ev), sensor["bloom"])
    rgb = white_balance(sense(rgb, sensor["noise"], rng), sensor["white_balance"])
    return encode(saturate(rgb, sensor["saturation"]), sensor["bit_depth"])
