"""``scene.hdri``: one of the CC0 Poly Haven HDRIs that Blender ships (by name), an image file, or a folder
of the user's own, one drawn per sequence by the recipe's seed.

The names are found without importing bpy: in the installed bpy package's files (the bpy wheel) or beside
the running interpreter (an official Blender's bundled Python), ``<version>/datafiles/studiolights/world``.
"""

from __future__ import annotations

import difflib
import glob
import importlib.util
import os
import random
import sys

from .validate import File, Spec

BUILT_IN = ["city", "courtyard", "forest", "interior", "night", "studio", "sunrise", "sunset"]
HDRI_MAGIC = (b"#?RADIANCE", b"#?RGBE", b"\x76\x2f\x31\x01")  # Radiance HDR; OpenEXR
SUFFIXES = (".hdr", ".exr")
WORLDS = os.path.join("studiolights", "world")  # in Blender's datafiles/


def built_in_folder() -> str | None:
    """The folder of Blender's world HDRIs, or None where no Blender is installed."""
    roots = []
    spec = importlib.util.find_spec("bpy")
    if spec is not None and spec.origin and os.path.isfile(spec.origin):  # the bpy wheel: bpy/<version>/
        roots.append(os.path.dirname(spec.origin))
    roots.append(os.path.dirname(os.path.dirname(sys.prefix)))  # Blender's <version>/python/
    for root in roots:
        found = sorted(glob.glob(os.path.join(glob.escape(root), "*", "datafiles", WORLDS))) + \
            sorted(glob.glob(os.path.join(glob.escape(root), "datafiles", WORLDS)))
        if found:
            return found[-1]
    return None


def built_in_file(folder: str, name: str) -> str:
    """The file of the built-in HDRI ``name`` in a Blender's world HDRI ``folder``."""
    return os.path.join(folder, f"{name}.exr")


class Hdri(Spec):
    """A built-in name, a .hdr/.exr file, or a folder holding some; resolves to the name (checked to be
    installed; the rendering Blender loads its own copy, so neither the metadata nor the manifest's
    fingerprint depends on where Blender is installed), an absolute file path, or for a folder to the
    sorted list of its images (``draw`` picks one)."""

    def __init__(self, **kw):
        super().__init__(**kw)
        self.file = File(suffixes=SUFFIXES, magic=HDRI_MAGIC)

    def expected(self):
        return f"one of {', '.join(BUILT_IN)}, a .hdr or .exr file, or a folder of them"

    def check(self, value, path, ctx):
        if value in BUILT_IN:
            folder = built_in_folder()
            if folder is None or not os.path.isfile(built_in_file(folder, value)):
                raise ctx.fail(path, f"expected a Blender installation holding the built-in HDRI {value!r}, "
                               "found none (install bpy, or give a file)")
            return value
        if isinstance(value, str) and value.strip():
            folder = os.path.abspath(os.path.join(ctx.base_dir, os.path.expanduser(value)))
            if os.path.isdir(folder):
                images = sorted(os.path.join(folder, n) for n in os.listdir(folder) if n.lower().endswith(SUFFIXES))
                if not images:
                    raise ctx.fail(path, f"expected a folder holding .hdr or .exr files, got {value!r} (none in it)")
                return [self.file.check(image, path, ctx) for image in images]
            if "/" not in value and "." not in value:  # a name, not a path: say which names there are
                close = difflib.get_close_matches(value, BUILT_IN, n=1)
                raise ctx.expected(path, self.expected(), value, f" (did you mean {close[0]!r}?)" if close else "")
        return self.file.check(value, path, ctx)


def draw(hdri, seed):
    """The recipe's HDRI file: ``hdri`` itself, or for a folder's list one drawn by ``seed``."""
    return random.Random(f"{seed}/hdri").choice(hdri) if isinstance(hdri, list) else hdri
