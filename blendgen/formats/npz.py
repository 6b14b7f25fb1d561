"""Byte-reproducible ``.npz`` archives (``np.load`` reads them): ``np.savez_compressed`` stamps every
member with the current time, so the same arrays would give different bytes on every run. NumPy and
the standard library only (the Blender side writes ``meshes.npz`` with it)."""

from __future__ import annotations

import os
import zipfile

import numpy as np

ZIP_EPOCH = (1980, 1, 1, 0, 0, 0)  # the earliest time a zip member can carry


def write_npz(path: str | os.PathLike, arrays: dict[str, np.ndarray]) -> None:
    """Write ``arrays`` compressed, in the given order, with fixed member times."""
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for name, array in arrays.items():
            member = zipfile.ZipInfo(f"{name}.npy", date_time=ZIP_EPOCH)
            member.compress_type = zipfile.ZIP_DEFLATED
            with archive.open(member, "w", force_zip64=True) as handle:
                np.lib.format.write_array(handle, np.asanyarray(array), allow_pickle=False)
