"""The final pass in the dataset: ``training/final*/`` from the motion-blurred renders of
``renders/<seq>/<view>/``, through the recipe's image pipeline, in one place.

Without ``render.sensor`` (``final_XXXX.png``): a per-frame exposure change (the same for both views of a
stereo pair, which share one exposure), applied in linear light, then Gaussian noise per pixel and channel
in 8-bit levels. With it (``final_XXXX.exr``, linear light): the camera model of blendgen/export/sensor.py,
at each frame's exposure (fixed or auto, metered on the left view; plus the same exposure jitter), then the
compression as delivered: JPEG per frame, or a video per view (``video/<seq>/final.mp4``,
``final_right.mp4``) decoded back into the PNGs. Everything is seeded by the recipe's seed, the frame
and the view: same renders, same bytes.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from pathlib import Path

import cv2
import numpy as np

from blendgen.conventions import final_name, linear_to_srgb, srgb_to_linear
from blendgen.exr import read_channels
from blendgen.export import sensor as model
from blendgen.export.files import link_or_copy, place_rgb_png
from blendgen.export.source import ExportError, RenderedSequence, sensor_enabled
from blendgen.formats.masks import read_png_rgb, write_png, write_png_rgb
from blendgen.recipe.errors import RecipeError
from blendgen.recipe.schema import SENSOR
from blendgen.recipe.validate import Context, check

FINAL_STREAM = 0xF1A1  # keeps these random numbers apart from the recipe seed's other uses
PRODUCTS = {"left": ["final", "final_left"], "right": ["final_right"]}  # each view's training/ folders
VIDEOS = {"left": "final.mp4", "right": "final_right.mp4"}  # in video/<seq>/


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


def read_linear(path: Path, exposure: float = 0.0) -> np.ndarray:
    """(H,W,3) float32 linear RGB of a final-pass EXR, times 2^``exposure`` (render.exposure, which
    Blender applies to its PNGs but not to EXRs)."""
    channels = read_channels(path)
    rgb = np.stack([channels[c] for c in "RGB"], axis=-1)
    return rgb * np.float32(2.0 ** exposure) if exposure else rgb


def jpeg(image: np.ndarray, quality: int) -> np.ndarray:
    """``image`` (8-bit RGB) through a JPEG of ``quality`` (OpenCV's libjpeg, 4:2:0 chroma), decoded."""
    ok, encoded = cv2.imencode(".jpg", image[..., ::-1], [cv2.IMWRITE_JPEG_QUALITY, quality])
    if not ok:
        raise ValueError(f"OpenCV could not encode a {image.shape} JPEG")
    return np.ascontiguousarray(cv2.imdecode(encoded, cv2.IMREAD_COLOR)[..., ::-1])


def write_image(path: Path, image: np.ndarray) -> None:
    """An 8- or 16-bit RGB PNG."""
    write_png(path, image[..., ::-1])


def _place(destinations: list[Path]) -> None:
    for other in destinations[1:]:
        link_or_copy(destinations[0], other)


def _write_final(src: Path, destinations: list[Path], stops: float, noise: float,
                 rng: np.random.Generator) -> None:
    """The view's final image into its first destination (hard-linked into the others)."""
    if stops == 0 and noise == 0:
        place_rgb_png(src, destinations[0])
    else:
        write_png_rgb(destinations[0], sensor_image(read_png_rgb(src), stops, noise, rng))
    _place(destinations)


class FinalPass:
    """One sequence's final pass: ``jobs(frame)`` writes a frame's images, ``finish()`` what needs the whole
    sequence (its videos, which replace every frame's images: with them, the pass is made whole every time),
    once every frame's jobs are done."""

    def __init__(self, seq: RenderedSequence, training: Callable[[str, int, str], Path], video: Path,
                 meters: dict[int, float] | None = None, last: int | None = None):
        """``meters``: frames' auto-exposure meters known already (``state``), which are not metered again;
        ``last``: the last frame to make (default: the sequence's; auto exposure meters the frames up to it)."""
        self.seq, self.training, self.video = seq, training, video
        self.final = seq.final
        self.seed = seq.metadata["recipe"]["seed"]
        self.views = [v for v in PRODUCTS if v == "left" or seq.stereo]
        self.sensor = self._sensor() if self.final is not None and sensor_enabled(seq.metadata["recipe"]) else None
        self.meters: list[float] | None = None  # each frame's, with auto exposure
        if self.sensor is not None:
            width, height = seq.size
            self.falloff = {v: model.falloff(self.sensor["vignetting"], seq.K(v), width, height) for v in self.views}
            self.exposures = self._exposures(meters or {}, last or seq.frame_count)

    def _sensor(self) -> dict:
        """The metadata's sensor block, checked as a recipe's is."""
        path = self.seq.directory / "metadata.json"
        try:
            return check(SENSOR, self.seq.metadata["recipe"]["render"]["sensor"], ("recipe", "render", "sensor"),
                         Context(str(path), {}, str(self.seq.directory)))
        except RecipeError as e:
            raise ExportError(str(e)) from None

    def _source(self, view: str, frame: int) -> Path:
        return self.seq.directory / view / final_name(frame, ".exr" if self.sensor else ".png")

    def _linear(self, view: str, frame: int) -> np.ndarray:
        return read_linear(self._source(view, frame), self.seq.metadata["recipe"]["render"]["exposure"])

    def _exposures(self, known: dict[int, float], last: int) -> list[float]:
        """Each frame's EV up to ``last``: the controller's (auto exposure meters the left view after the lens
        stage; the ``known`` meters are taken as they are) plus the frame's exposure jitter."""
        exposure, frames = self.sensor["exposure"], range(1, last + 1)
        meters = [0.0] * len(frames)
        if exposure["mode"] == "auto":
            K = self.seq.K("left")
            self.meters = meters = [known[f] if f in known else
                                    model.meter(model.lens(self._linear("left", f), self.sensor, self.falloff["left"],
                                                           K), exposure) for f in frames]
        jitter = self.final["exposure_jitter"]
        return [ev + exposure_stops(self.seed, f, jitter) for ev, f in zip(model.exposure_values(meters, exposure),
                                                                            frames)]

    def state(self, frame: int) -> dict:
        """What a resumed export needs of the frame to make the others' images: its auto-exposure meter."""
        return {} if self.meters is None else {"meter": self.meters[frame - 1]}

    def _destinations(self, view: str, frame: int) -> list[Path]:
        return [self.training(name, frame, ".png") for name in PRODUCTS[view]]

    def jobs(self, frame: int) -> list:
        """The writes of the frame's final-pass images (none when the final pass is off)."""
        if self.final is None:
            return []
        jobs = []
        for number, view in enumerate(self.views, start=1):
            # final/ and final_left/ get the same image: one noise draw per view
            rng = np.random.default_rng([self.seed, FINAL_STREAM, frame, number])
            destinations = self._destinations(view, frame)
            if self.sensor is None:
                jobs.append(partial(_write_final, self._source(view, frame), destinations,
                                    exposure_stops(self.seed, frame, self.final["exposure_jitter"]),
                                    self.final["noise"], rng))
            else:
                jobs.append(partial(self._write_sensor, view, frame, destinations, rng))
        return jobs

    def _write_sensor(self, view: str, frame: int, destinations: list[Path], rng: np.random.Generator) -> None:
        image = model.sensor_image(self._linear(view, frame), self.sensor, self.exposures[frame - 1],
                                   self.falloff[view], self.seq.K(view), rng)
        compression = self.sensor["compression"]
        if compression["codec"] == "jpeg":
            image = jpeg(image, compression["quality"])
        write_image(destinations[0], image)
        _place(destinations)

    def videos(self) -> list[Path]:
        """The MP4 of each view (none without video compression)."""
        if self.sensor is None or self.sensor["compression"]["codec"] not in ("h264", "h265"):
            return []
        return [self.video / VIDEOS[view] for view in self.views]

    def finish(self) -> None:
        """Each view's frames through the video codec: the MP4 kept, its decoded frames replace the PNGs."""
        if not self.videos():
            return
        from blendgen.export.video import read_video, write_video  # PyAV, needed for video only

        compression = self.sensor["compression"]
        frames = range(1, self.seq.frame_count + 1)
        for view, path in zip(self.views, self.videos()):
            write_video(path, (read_png_rgb(self._destinations(view, f)[0]) for f in frames), self.seq.metadata["fps"],
                        compression["codec"], compression["crf"], compression["bitrate"])
            decoded = 0
            for frame, image in zip(frames, read_video(path, self.seq.size)):
                destinations = self._destinations(view, frame)
                write_png_rgb(destinations[0], image)
                _place(destinations)
                decoded += 1
            if decoded != len(frames):
                raise ExportError(f"{path}: {decoded} frames decoded, expected {len(frames)}")
