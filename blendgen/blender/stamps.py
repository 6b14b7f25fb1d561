"""Byte-reproducible render files: remove what Blender and Cycles stamp in that changes from run to run.

blendgen turns Blender's own stamp metadata off (date, time, render time, ...; see render.configure),
but Cycles always adds ``cycles.<layer>.{total,render,synchronization}_time`` to the render result.
PNG: every text chunk is dropped (none carries image data). EXR: the digits of those time attributes
become zeros in place, so the header keeps its length and the file stays valid. Standard library only:
this runs inside Blender's bundled Python.
"""

import struct

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
PNG_TEXT_CHUNKS = {b"tEXt", b"zTXt", b"iTXt", b"tIME"}
EXR_MAGIC = b"\x76\x2f\x31\x01"
EXR_MULTIPART = 0x1000  # version-field flag: several headers, ended by an empty one


def scrub_png(data: bytes) -> bytes:
    """The PNG without its text and time chunks."""
    if not data.startswith(PNG_SIGNATURE):
        raise ValueError("not a PNG file")
    kept, at = [PNG_SIGNATURE], len(PNG_SIGNATURE)
    while at < len(data):
        (length,) = struct.unpack_from(">I", data, at)
        chunk = data[at:at + 12 + length]
        if chunk[4:8] not in PNG_TEXT_CHUNKS:
            kept.append(chunk)
        at += 12 + length
    return b"".join(kept)


def _zero_digits(value: bytes) -> bytes:
    return value.translate(bytes.maketrans(b"123456789", b"000000000"))


def scrub_exr(data: bytes) -> bytes:
    """The EXR with the digits of Cycles' time attributes set to 0 (same length, every header)."""
    if not data.startswith(EXR_MAGIC):
        raise ValueError("not an OpenEXR file")
    (version,) = struct.unpack_from("<I", data, 4)
    out, at = bytearray(data), 8
    while True:  # headers
        if data[at] == 0:  # an empty header ends a multi-part file's header list
            break
        while data[at] != 0:  # attributes: name\0 type\0 int32 size, value
            name_end = data.index(b"\0", at)
            type_end = data.index(b"\0", name_end + 1)
            (size,) = struct.unpack_from("<i", data, type_end + 1)
            start = type_end + 5
            name, kind = data[at:name_end], data[name_end + 1:type_end]
            if kind == b"string" and name.startswith(b"cycles.") and name.endswith(b"_time"):
                out[start:start + size] = _zero_digits(data[start:start + size])
            at = start + size
        at += 1  # the header's terminating null
        if not version & EXR_MULTIPART:
            break
    return bytes(out)


def scrub(path) -> None:
    """Rewrite a Blender PNG or EXR file at ``path`` without its run-dependent metadata."""
    with open(path, "rb") as handle:
        data = handle.read()
    clean = scrub_exr(data) if data.startswith(EXR_MAGIC) else scrub_png(data)
    if clean != data:
        with open(path, "wb") as handle:
            handle.write(clean)
