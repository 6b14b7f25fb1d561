"""Whole PNG and EXR files: Blender's renders are checked complete and made reproducible before they are
renamed into place, and the exporter checks them again before it reads them.

Complete: Blender writes truncated files without an error on a full disk, so every file is checked:
a PNG's chunks must run from the signature to an IEND ending the file; an EXR's headers must parse and
every chunk its offset tables point at must lie in the file. An incomplete file raises
IncompleteFile, naming it (``check_complete``; ``finish`` checks and scrubs).

Reproducible: blendgen turns Blender's own stamp metadata off (date, time, render time, ...; see
render.configure), but Cycles always adds ``cycles.<layer>.{total,render,synchronization}_time`` to
the render result. PNG: every text chunk is dropped (none carries image data). EXR: the digits of those
time attributes become zeros in place, so the header keeps its length and the file stays valid.

Standard library only: this runs inside Blender's bundled Python too.
"""

import os
import struct

from blendgen.atomic import WriteFailed

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
PNG_TEXT_CHUNKS = {b"tEXt", b"zTXt", b"iTXt", b"tIME"}
EXR_MAGIC = b"\x76\x2f\x31\x01"
EXR_MULTIPART = 0x1000  # version-field flag: several headers, ended by an empty one
EXR_LINES_PER_CHUNK = {0: 1, 1: 1, 2: 1, 3: 16, 4: 32, 5: 16, 6: 32, 7: 32, 8: 256, 9: 256}  # by compression


class IncompleteFile(WriteFailed):
    """A PNG or EXR that is not whole (written on a full disk, or cut short since)."""


def _chunks(data: bytes):
    """(kind, start, end) of each PNG chunk; raises ValueError where the file is cut short."""
    at = len(PNG_SIGNATURE)
    while at < len(data):
        if at + 12 > len(data):
            raise ValueError("a chunk header is cut short")
        (length,) = struct.unpack_from(">I", data, at)
        end = at + 12 + length
        if end > len(data):
            raise ValueError("a chunk is cut short")
        yield data[at + 4:at + 8], at, end
        at = end


def scrub_png(data: bytes) -> bytes:
    """The PNG without its text and time chunks; ValueError unless it is complete."""
    if not data.startswith(PNG_SIGNATURE):
        raise ValueError("no PNG signature")
    chunks = list(_chunks(data))
    if not chunks or chunks[0][0] != b"IHDR" or chunks[-1][0] != b"IEND" or b"IDAT" not in {c[0] for c in chunks}:
        raise ValueError("no IHDR, IDAT and IEND chunks")
    return PNG_SIGNATURE + b"".join(data[a:b] for kind, a, b in chunks if kind not in PNG_TEXT_CHUNKS)


def _zero_digits(value: bytes) -> bytes:
    return value.translate(bytes.maketrans(b"123456789", b"000000000"))


def _exr_headers(data: bytes, out: bytearray) -> tuple[list[dict], int]:
    """Each header's attributes ({name: (type, value bytes)}), zeroing Cycles' times in ``out``; and the
    offset where the headers end."""
    (version,) = struct.unpack_from("<I", data, 4)
    headers, at = [], 8
    while True:
        if data[at] == 0:  # an empty header ends a multi-part file's header list
            at += 1
            break
        header = {}
        while data[at] != 0:  # attributes: name\0 type\0 int32 size, value
            name_end = data.index(b"\0", at)
            type_end = data.index(b"\0", name_end + 1)
            (size,) = struct.unpack_from("<i", data, type_end + 1)
            start = type_end + 5
            if size < 0 or start + size > len(data):
                raise ValueError("a header attribute runs past the end")
            name, kind = data[at:name_end], data[name_end + 1:type_end]
            header[name] = (kind, data[start:start + size])
            if kind == b"string" and name.startswith(b"cycles.") and name.endswith(b"_time"):
                out[start:start + size] = _zero_digits(data[start:start + size])
            at = start + size
        at += 1  # the header's terminating null
        headers.append(header)
        if not version & EXR_MULTIPART:
            break
    return headers, at


def _chunk_count(header: dict) -> int:
    if b"chunkCount" in header:
        return struct.unpack("<i", header[b"chunkCount"][1])[0]
    _, ymin, _, ymax = struct.unpack("<iiii", header[b"dataWindow"][1])
    return -(-(ymax - ymin + 1) // EXR_LINES_PER_CHUNK[header[b"compression"][1][0]])


def scrub_exr(data: bytes) -> bytes:
    """The EXR with the digits of Cycles' time attributes set to 0 (same length, every header);
    ValueError unless it is complete."""
    if not data.startswith(EXR_MAGIC):
        raise ValueError("no OpenEXR magic number")
    out = bytearray(data)
    try:
        headers, at = _exr_headers(data, out)
        multipart = len(headers) > 1 or bool(struct.unpack_from("<I", data, 4)[0] & EXR_MULTIPART)
        counts = [_chunk_count(h) for h in headers]
        offsets = struct.unpack_from(f"<{sum(counts)}q", data, at)
        table_end = at + 8 * sum(counts)
        for offset in offsets:  # each chunk: [part number], y, data size, data
            head = 12 if multipart else 8
            if offset < table_end or offset + head > len(data):
                raise ValueError("a chunk lies past the end")
            (size,) = struct.unpack_from("<i", data, offset + head - 4)
            if size < 0 or offset + head + size > len(data):
                raise ValueError("a chunk is cut short")
    except (IndexError, KeyError, struct.error) as e:
        raise ValueError(f"malformed ({e})") from None
    return bytes(out)


def _scrubbed(path, name) -> tuple[bytes, bytes]:
    """(the file's bytes, the same without run-dependent metadata); IncompleteFile unless it is whole."""
    with open(path, "rb") as handle:
        data = handle.read()
    try:
        return data, scrub_exr(data) if data.startswith(EXR_MAGIC) else scrub_png(data)
    except ValueError as e:
        raise IncompleteFile(f"{name}: incomplete, {len(data)} bytes ({e})") from None


def check_complete(path) -> None:
    """Raise IncompleteFile unless the PNG or EXR at ``path`` is whole."""
    _scrubbed(path, path)


def finish(path, name=None) -> None:
    """Check the PNG or EXR Blender wrote at ``path`` is complete (IncompleteFile naming ``name``, default
    ``path``, if not) and rewrite it without its run-dependent metadata."""
    try:
        data, clean = _scrubbed(path, name or path)
    except IncompleteFile as e:
        raise IncompleteFile(f"{e}: written so by Blender; is the disk full?") from None
    if clean != data:
        with open(path, "wb") as handle:
            handle.write(clean)
        if os.path.getsize(path) != len(clean):
            raise IncompleteFile(f"{name or path}: written incompletely: is the disk full?")
