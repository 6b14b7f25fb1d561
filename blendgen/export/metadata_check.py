"""What an export trusts of ``renders/<seq>/metadata.json``: nothing it has not checked here first.

Every field the exporters read has its type, and its shape or range, checked against the structure
below; anything else in the file is ignored. The first problem is one line naming the file, the key path
and what was expected.
"""

from __future__ import annotations

import math

from blendgen.export.classes import BY_NAME
from blendgen.lens import MODELS
from blendgen.recipe.errors import format_path, short_repr

# A spec is a type (int, float: any finite number, str, bool), ("matrix", rows, cols), ("list", spec),
# ("optional", spec), ("map", value spec) (any string keys) or a dict of required keys -> specs.
MATRIX4 = ("matrix", 4, 4)
VECTOR3 = ("matrix", 1, 3)
FRAME = {
    "frame": int, "time": float,
    "cameras": ("map", {"world_from_camera": MATRIX4}),
    "drones": ("list", {"id": int, "world_from_body": MATRIX4, "position": VECTOR3, "velocity": VECTOR3,
                        "parts": ("map", MATRIX4)}),
}
WORLD = ("map", MATRIX4)  # a frame's optional "world": the poses of the world's moving parts
RECIPE = {
    "seed": int, "camera": {"baseline": ("optional", float)},
    "render": {"final": {"enabled": bool}}, "ground_truth": {"supersample": int},
    "drones": ("list", {"library": ("optional", str)}),
}
METADATA = {
    "sequence": str, "fps": float, "resolution": ("matrix", 1, 2), "views": ("list", str),
    "baseline": ("optional", float), "intrinsics": ("map", ("matrix", 3, 3)), "supersample": int,
    "objects": ("list", {"index": int, "drone": int, "part": str, "propeller": bool, "wing": bool}),
    "drones": ("list", {"id": int, "name": str, "class": str}), "frames": ("list", FRAME), "recipe": RECIPE,
}


LENS = {"model": str, "distortion": ("list", float)}  # "lens", when given and not null (blendgen.lens)


class MetadataError(ValueError):
    def __init__(self, path, what, got):
        super().__init__(f"{format_path(path)}: expected {what}, got {short_repr(got)}")


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _check(value, spec, path):
    if spec is float:
        if not _number(value):
            raise MetadataError(path, "a finite number", value)
    elif spec is int or spec is str or spec is bool:
        if not isinstance(value, spec) or (spec is int and isinstance(value, bool)):
            raise MetadataError(path, f"a {spec.__name__}", value)
    elif isinstance(spec, dict):
        if not isinstance(value, dict):
            raise MetadataError(path, "a mapping", value)
        for key, inner in spec.items():
            if key not in value:
                raise MetadataError(path + (key,), "this key", "nothing")
            _check(value[key], inner, path + (key,))
    elif spec[0] == "optional":
        if value is not None:
            _check(value, spec[1], path)
    elif spec[0] == "list":
        if not isinstance(value, list):
            raise MetadataError(path, "a list", value)
        for i, item in enumerate(value):
            _check(item, spec[1], path + (i,))
    elif spec[0] == "map":
        if not isinstance(value, dict) or not all(isinstance(k, str) for k in value):
            raise MetadataError(path, "a mapping", value)
        for key, item in value.items():
            _check(item, spec[1], path + (key,))
    else:  # ("matrix", rows, cols): a list of cols numbers when rows is 1, else rows such lists
        _, rows, cols = spec
        flat = [value] if rows == 1 else value
        if not isinstance(flat, list) or len(flat) != rows or not all(
                isinstance(row, list) and len(row) == cols and all(map(_number, row)) for row in flat):
            raise MetadataError(path, f"{'a list of ' if rows == 1 else f'{rows} lists of '}{cols} numbers", value)


def check_metadata(metadata) -> None:
    """Raise MetadataError (one line: key path and expectation) unless ``metadata`` is consistent."""
    _check(metadata, METADATA, ())
    if not metadata["frames"]:
        raise MetadataError(("frames",), "at least one frame", metadata["frames"])
    views = metadata["views"]
    if views not in (["left"], ["left", "right"]):
        raise MetadataError(("views",), "['left'] or ['left', 'right']", views)
    width, height = metadata["resolution"]
    if not all(isinstance(v, int) and 8 <= v <= 8192 for v in (width, height)):
        raise MetadataError(("resolution",), "[W, H], integers in [8, 8192]", metadata["resolution"])
    if not 1 <= metadata["supersample"] <= 4:
        raise MetadataError(("supersample",), "an integer in [1, 4]", metadata["supersample"])
    if any(view not in metadata["intrinsics"] for view in views):
        raise MetadataError(("intrinsics",), f"intrinsics of the views {views}", sorted(metadata["intrinsics"]))
    if metadata.get("lens") is not None:
        _check(metadata["lens"], LENS, ("lens",))
        model, count = metadata["lens"]["model"], len(metadata["lens"]["distortion"])
        if model not in MODELS or count != len(MODELS[model]):
            raise MetadataError(("lens",), "a model of " + ", ".join(MODELS) + " with its OpenCV coefficients",
                                metadata["lens"])
    ids = [d["id"] for d in metadata["drones"]]
    for i, drone in enumerate(metadata["drones"]):
        if drone["class"] not in BY_NAME:
            raise MetadataError(("drones", i, "class"), f"one of {', '.join(map(repr, BY_NAME))}", drone["class"])
    for i, frame in enumerate(metadata["frames"]):
        if frame["frame"] != i + 1:
            raise MetadataError(("frames", i, "frame"), f"frame {i + 1} (frames are numbered 1..N in order)",
                                frame["frame"])
        if sorted(frame["cameras"]) != sorted(views):
            raise MetadataError(("frames", i, "cameras"), f"the views {views}", sorted(frame["cameras"]))
        if [d["id"] for d in frame["drones"]] != ids:
            raise MetadataError(("frames", i, "drones"), f"the drones {ids}", [d["id"] for d in frame["drones"]])
        _check(frame.get("world", {}), WORLD, ("frames", i, "world"))  # the world's moving parts (drone 0)
        if sorted(frame.get("world", {})) != sorted(metadata["frames"][0].get("world", {})):
            raise MetadataError(("frames", i, "world"), "the moving parts of frame 1",
                                sorted(frame.get("world", {})))
    parts = {(d["id"], p) for d in metadata["frames"][0]["drones"] for p in d["parts"]}
    parts |= {(0, p) for p in metadata["frames"][0].get("world", {})}
    for i, entry in enumerate(metadata["objects"]):
        if entry["index"] < 1 or (entry["drone"], entry["part"]) not in parts:
            raise MetadataError(("objects", i), "an index >= 1 naming a drone part (or, with drone 0, a moving "
                                "part of the world) of the frames", entry)
