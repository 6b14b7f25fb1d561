"""MP4 video (H.264 or H.265) of 8-bit RGB frames through PyAV (FFmpeg's libraries, from PyPI), and back.

Frames are stored as YUV 4:2:0 (what cameras and players use), so an odd width or height is padded by
one repeated column or row, which decoding crops again. Each encoder runs on one thread with given
timestamps: the same frames and settings give the same bytes in every new process (`blendgen export`
runs). Known issue: within one long-running process that has exported before, an encode was seen (in
about a quarter of test runs) to differ from that, its cause not yet found.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from fractions import Fraction
from pathlib import Path

import av
import numpy as np

from blendgen.atomic import atomic_write

CODECS = {"h264": "libx264", "h265": "libx265"}


def _even(rgb: np.ndarray) -> np.ndarray:
    h, w = rgb.shape[:2]
    return np.pad(rgb, ((0, h % 2), (0, w % 2), (0, 0)), mode="edge") if h % 2 or w % 2 else rgb


def write_video(path: Path, frames: Iterable[np.ndarray], fps: float, codec: str = "h264", crf: int | None = 23,
                bitrate: float | None = None) -> None:
    """Encode (H,W,3) uint8 RGB ``frames`` at ``fps`` into an MP4 at ``path``: constant quality ``crf``
    or, given, an average ``bitrate`` (kbit/s)."""
    with atomic_write(path) as tmp:
        with av.open(str(tmp), mode="w", format="mp4") as container:
            stream = None
            for number, rgb in enumerate(frames):
                rgb = _even(np.ascontiguousarray(rgb))
                if stream is None:
                    # one encoder thread: the same bytes whatever the machine's load and core count
                    options = {"x265-params": "log-level=error:pools=1:frame-threads=1"} if codec == "h265" \
                        else {"threads": "1"}
                    if bitrate is None:
                        options["crf"] = str(crf)
                    rate = Fraction(fps).limit_denominator(1001)
                    stream = container.add_stream(CODECS[codec], rate=rate, options=options)
                    codec_context = stream.codec_context
                    codec_context.height, codec_context.width = rgb.shape[:2]
                    codec_context.pix_fmt = "yuv420p"
                    if bitrate is not None:
                        codec_context.bit_rate = int(bitrate * 1000)
                frame = av.VideoFrame.from_ndarray(rgb, format="rgb24")
                frame.pts, frame.time_base = number, 1 / rate  # timestamps given, never left to the library
                for packet in stream.encode(frame):
                    container.mux(packet)
            if stream is not None:
                for packet in stream.encode():
                    container.mux(packet)


def read_video(path: Path, size: tuple[int, int] | None = None) -> Iterator[np.ndarray]:
    """The frames of a video as (H,W,3) uint8 RGB, cropped to ``size`` (width, height) when given."""
    with av.open(str(path)) as container:
        for frame in container.decode(video=0):
            rgb = frame.to_ndarray(format="rgb24")
            yield rgb if size is None else np.ascontiguousarray(rgb[:size[1], :size[0]])
