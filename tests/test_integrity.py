"""Blender's PNG and EXR files: incomplete ones are caught, run-dependent metadata (Cycles' render times)
is removed."""

import struct
import zlib

import cv2
import numpy as np
import OpenEXR

import pytest

from blendgen.formats.integrity import IncompleteFile, check_complete, finish


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def png_with_text(path, image, render_time):
    """A PNG as Blender writes one: the image plus tEXt chunks with a render time, before the pixels."""
    ok, encoded = cv2.imencode(".png", image)
    data = encoded.tobytes()
    first_idat = data.index(b"IDAT") - 4
    text = _chunk(b"tEXt", b"cycles.beauty.render_time\x00" + render_time) + _chunk(b"tEXt", b"Frame\x00001")
    path.write_bytes(data[:first_idat] + text + data[first_idat:])


def test_png_text_chunks_go_and_the_pixels_stay(tmp_path):
    image = np.random.default_rng(1).integers(0, 256, (12, 16, 3), dtype=np.uint8)
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    png_with_text(a, image, b"00:01.27")
    png_with_text(b, image, b"00:03.02")
    assert a.read_bytes() != b.read_bytes()
    finish(a), finish(b)
    assert a.read_bytes() == b.read_bytes() and b"tEXt" not in a.read_bytes()
    assert np.array_equal(cv2.imread(str(a)), image)


def exr_with_times(path, times):
    """A two-part EXR like Blender's, each part's header carrying Cycles' time attributes."""
    parts = []
    for name, value in (("beauty", 1.0), ("data", 2.0)):
        header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage,
                  f"cycles.{name}.render_time": times, f"cycles.{name}.samples": "16", "name": name}
        parts.append(OpenEXR.Part(header, {f"{name}.Depth.Z": np.full((4, 6), value, np.float32)}))
    OpenEXR.File(parts).write(str(path))


def test_exr_time_digits_become_zeros_in_every_part(tmp_path):
    a, b = tmp_path / "a.exr", tmp_path / "b.exr"
    exr_with_times(a, "00:01.27")
    exr_with_times(b, "00:03.02")
    assert a.read_bytes() != b.read_bytes()
    finish(a), finish(b)
    assert a.read_bytes() == b.read_bytes()
    parts = OpenEXR.File(str(a)).parts
    assert [p.header["cycles.beauty.render_time" if i == 0 else "cycles.data.render_time"]
            for i, p in enumerate(parts)] == ["00:00.00", "00:00.00"]
    assert parts[0].header["cycles.beauty.samples"] == "16"  # other attributes stay
    assert (parts[1].channels["data.Depth.Z"].pixels == 2.0).all()


@pytest.mark.parametrize("kind", ["png", "exr"])
def test_a_file_cut_short_anywhere_is_incomplete_and_named(tmp_path, kind):
    path = tmp_path / f"whole.{kind}"
    if kind == "png":
        png_with_text(path, np.random.default_rng(2).integers(0, 256, (40, 30, 3), dtype=np.uint8), b"00:00.10")
    else:
        exr_with_times(path, "00:00.10")
    data = path.read_bytes()
    cut = tmp_path / f"cut.{kind}"
    for length in sorted({0, 7, 8, 30, len(data) // 3, len(data) // 2, len(data) - 20, len(data) - 1}):
        cut.write_bytes(data[:length])
        with pytest.raises(IncompleteFile, match=r"^frame_0001\.\w+: incomplete, \d+ bytes .*is the disk full"):
            finish(cut, name=f"frame_0001.{kind}")
        with pytest.raises(IncompleteFile, match=r"cut\.\w+: incomplete"):
            check_complete(cut)
    finish(path)  # the whole file is fine
