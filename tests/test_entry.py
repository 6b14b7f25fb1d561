"""`blender -b -P blendgen/blender/entry.py -- RECIPE -o DIR`, run the way an official Blender runs it."""

import subprocess
import sys
from pathlib import Path

import numpy
import pytest

from conftest import REPO, blendgen, load_metadata, tiny_recipe, write_recipe

pytestmark = pytest.mark.render
ENTRY = REPO / "blendgen" / "blender" / "entry.py"


def blender_like_python(tmp_path: Path) -> Path:
    """A folder exposing only bpy and numpy: with `python -I -S` nothing else outside the stdlib imports."""
    site = tmp_path / "blender-site"
    site.mkdir()
    installed = Path(numpy.__file__).parents[1]  # the site-packages holding the bpy and numpy wheels
    for name in ("bpy", "numpy", "numpy.libs"):
        if (installed / name).exists():
            (site / name).symlink_to(installed / name)
    return site


def run_entry(site: Path, *args):
    bootstrap = (
        "import runpy, sys\n"
        f"sys.path.append({str(site)!r})\n"
        f"sys.argv = ['blender', '-b', '-P', {str(ENTRY)!r}, '--', *{[str(a) for a in args]!r}]\n"
        "for name in ('yaml', 'cv2', 'OpenEXR'):\n"
        "    try:\n"
        "        __import__(name)\n"
        "    except ImportError:\n"
        "        pass\n"
        "    else:\n"
        "        raise SystemExit(f'{name} must not be importable here')\n"
        f"runpy.run_path({str(ENTRY)!r}, run_name='__main__')\n"
    )
    return subprocess.run([sys.executable, "-I", "-S", "-c", bootstrap], capture_output=True, text=True, cwd="/")


def test_entry_renders_the_same_metadata_as_blendgen_render(tmp_path):
    recipe = write_recipe(tmp_path, tiny_recipe(frames=2, resolution=[64, 48]))
    blendgen("render", recipe, "-o", tmp_path / "cli", "--no-export")
    result = run_entry(blender_like_python(tmp_path), recipe, "-o", tmp_path / "entry")
    assert result.returncode == 0, result.stderr
    assert "frame 2 of 2" in result.stdout
    cli, entry = (load_metadata(tmp_path / side / "renders" / "tiny") for side in ("cli", "entry"))
    assert entry == cli
    assert (tmp_path / "entry" / "renders" / "tiny" / "right" / "frame_0002.exr").exists()


def test_entry_reports_a_bad_recipe_in_one_line(tmp_path):
    recipe = write_recipe(tmp_path, tiny_recipe(fps="fast"))
    result = run_entry(blender_like_python(tmp_path), recipe, "-o", tmp_path / "out")
    assert result.returncode == 2
    (line,) = result.stderr.strip().splitlines()
    assert str(recipe) in line and "fps" in line
    assert not (tmp_path / "out").exists()
