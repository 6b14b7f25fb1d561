"""Shared fixtures: tiny recipes written to temporary folders, rendered with the real bpy."""

import importlib
import importlib.metadata
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
DEFAULT_BPY = re.search(r"^DEFAULT_BPY := (\S+)$", (REPO / "Makefile").read_text(), re.M)[1]
# What is the same on every Blender (orchestration: workers, kills, Ctrl-C, Ray, resume) is tested with the
# default one only, to keep the suites of all Blender versions within CI's time (README, "Install")
default_blender_only = pytest.mark.skipif(importlib.metadata.version("bpy") != DEFAULT_BPY,
                                          reason=f"orchestration, the same on every Blender: tested with bpy {DEFAULT_BPY}")


def loader(module: str):
    """Import ``module`` of the loaders extra (torch, torchvision, ultralytics): skipped where it is not
    installed, unless BLENDGEN_LOADERS=1 (``make test LOADERS=1``, as CI runs), where it must be."""
    if os.environ.get("BLENDGEN_LOADERS") == "1":
        return importlib.import_module(module)
    return pytest.importorskip(module, reason="the loaders extra is not installed (make test LOADERS=1)")


def tiny_recipe(name="tiny", **changes):
    """A small stereo recipe in the empty scene: two micro quads (same model) and a large quad."""
    recipe = {
        "name": name,
        "seed": 1,
        "fps": 24,
        "frames": 4,
        "resolution": [160, 120],
        "scene": {"kind": "empty"},
        "camera": {"fov": 60, "baseline": 0.12, "position": [0, -2.5, 1.5], "look_at": [0, 0, 1.5]},
        "drones": [
            {"name": "alpha", "model": "micro_quad", "rpm": 9000, "color": [0.9, 0.1, 0.1],
             "flight": {"points": [[-0.4, 0, 1.5], [0.0, 0, 1.6]], "smooth": False}},
            {"name": "bravo", "model": "micro_quad", "rpm": 6000, "color": [0.1, 0.2, 0.9],
             "flight": {"points": [[0.4, 0.3, 1.3], [0.3, 0.0, 1.4], [0.5, -0.2, 1.2]], "smooth": True, "speed": 1.5}},
            {"name": "charlie", "model": "large_quad", "rpm": 4000,
             "flight": {"points": [[0.0, 2.0, 2.1], [-0.3, 1.6, 1.9]], "easing": "ease_in_out"}},
        ],
        "render": {"samples": 2},
    }
    recipe.update(changes)
    return recipe


def write_recipe(folder: Path, recipe: dict) -> Path:
    path = Path(folder) / f"{recipe['name']}.yaml"
    path.write_text(yaml.safe_dump(recipe, sort_keys=False))
    return path


def blendgen(*args, check=True):
    """Run the blendgen command line in a fresh interpreter."""
    result = subprocess.run([sys.executable, "-m", "blendgen", *map(str, args)], cwd=REPO,
                            capture_output=True, text=True)
    if check and result.returncode != 0:
        raise AssertionError(f"blendgen {' '.join(map(str, args))} failed:\n{result.stdout}\n{result.stderr}")
    return result


def load_metadata(render_dir: Path) -> dict:
    return json.loads((Path(render_dir) / "metadata.json").read_text())


def compared_files(root: Path) -> dict[str, bytes]:
    """Every file of a dataset root that must be byte-identical between two runs of the same recipes:
    all but the run's records (manifest.jsonl, logs/) and Blender's .blend files (they hold memory
    addresses)."""
    files = {}
    for path in sorted(Path(root).rglob("*")):
        name = path.relative_to(root).as_posix()
        if path.is_file() and path.suffix != ".blend" and name != "manifest.jsonl" and not name.startswith("logs/"):
            files[name] = path.read_bytes()
    return files


def drone_ids(render_dir: Path, frame: int, view: str = "left"):
    """The drone id (0 = none) of every pixel of a rendered frame: its Object Index mapped through the
    metadata's ``objects``."""
    from blendgen.export.source import RenderedSequence
    from blendgen.exr import read_passes

    seq = RenderedSequence(Path(render_dir), load_metadata(render_dir))
    return seq.object_tables[0][read_passes(seq.exr(view, frame)).index]


@pytest.fixture(scope="session")
def tiny_render(tmp_path_factory):
    """The tiny recipe rendered once (raw passes only) by `blendgen render --no-export`."""
    folder = tmp_path_factory.mktemp("tiny")
    recipe_path = write_recipe(folder, tiny_recipe())
    blendgen("render", recipe_path, "-o", folder / "out", "--no-export")
    return recipe_path, folder / "out" / "renders" / "tiny"
