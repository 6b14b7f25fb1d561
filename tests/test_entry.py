"""`blendgen setup-blender` and `blender -b -P blendgen/blender/entry.py -- RECIPE -o DIR`, run the way an
official Blender runs them: with a bundled Python of its own, which has bpy and numpy but no pip and no
PyYAML until set up (here a fresh virtual environment stands in for it; no Blender binary is at hand)."""

import os
import subprocess
import sys
from pathlib import Path

import numpy
import pytest

from conftest import REPO, blendgen, load_metadata, tiny_recipe, write_recipe

ENTRY = REPO / "blendgen" / "blender" / "entry.py"


def bundled_python(folder: Path) -> Path:
    """A Python like Blender's before setup: bpy and numpy in its site-packages, no pip, no PyYAML."""
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", folder], check=True)
    python = folder / "bin" / "python"
    site = Path(subprocess.run([python, "-I", "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                               capture_output=True, text=True, check=True).stdout.strip())
    installed = Path(numpy.__file__).parents[1]  # the site-packages holding the bpy and numpy wheels
    for name in ("bpy", "numpy", "numpy.libs"):
        if (installed / name).exists():
            (site / name).symlink_to(installed / name)
    return python


def run_entry(python: Path, *args):
    """What `blender -b -P entry.py -- ARGS` does: run the file as __main__ with Blender's own argv, ignoring
    PYTHONPATH and the user's site-packages."""
    bootstrap = (
        "import sys\n"
        f"sys.argv = ['blender', '-b', '-P', {str(ENTRY)!r}, '--', *{[str(a) for a in args]!r}]\n"
        f"code = compile(open({str(ENTRY)!r}).read(), {str(ENTRY)!r}, 'exec')\n"
        f"exec(code, {{'__name__': '__main__', '__file__': {str(ENTRY)!r}}})\n"
    )
    return subprocess.run([python, "-I", "-c", bootstrap], capture_output=True, text=True, cwd="/")


def imports(python: Path, module: str) -> bool:
    return subprocess.run([python, "-I", "-c", f"import {module}"], capture_output=True).returncode == 0


def test_entry_without_pyyaml_says_how_to_set_up_blender(tmp_path):
    python = bundled_python(tmp_path / "blender-python")
    assert imports(python, "bpy") and not imports(python, "yaml")
    recipe = write_recipe(tmp_path, tiny_recipe())
    result = run_entry(python, recipe, "-o", tmp_path / "out")
    assert result.returncode == 2
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith("blendgen: error: ") and "has no PyYAML" in line, line
    assert line.endswith("install it once with `blendgen setup-blender blender`"), line
    assert not (tmp_path / "out").exists()


@pytest.fixture(scope="module")
def set_up(tmp_path_factory):
    """A bundled Python after `blendgen setup-blender --python PYTHON`, and that command's result."""
    python = bundled_python(tmp_path_factory.mktemp("setup") / "blender-python")
    return python, blendgen("setup-blender", "--python", python, check=False)


def test_setup_blender_installs_pyyaml_into_the_bundled_python(set_up):
    python, result = set_up
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == [f"{python}: PyYAML installed; render with: blender -b -P {ENTRY} -- "
                                          "RECIPE -o DIR"]
    assert imports(python, "yaml")
    site = subprocess.run([python, "-I", "-c", "import yaml; print(yaml.__file__)"], capture_output=True,
                          text=True).stdout
    assert site.startswith(str(python.parents[1])), site  # its own site-packages, not the user's
    again = blendgen("setup-blender", "--python", python)
    assert again.stdout.splitlines() == [f"{python}: PyYAML imports already; nothing to do"]


@pytest.mark.render
def test_entry_renders_the_same_metadata_as_blendgen_render(tmp_path, set_up):
    python, _ = set_up
    recipe = write_recipe(tmp_path, tiny_recipe(frames=2, resolution=[64, 48]))
    blendgen("render", recipe, "-o", tmp_path / "cli", "--no-export")
    result = run_entry(python, recipe, "-o", tmp_path / "entry")
    assert result.returncode == 0, result.stderr
    assert not imports(python, "cv2") and not imports(python, "OpenEXR")
    assert "frame 2 of 2" in result.stdout
    cli, entry = (load_metadata(tmp_path / side / "renders" / "tiny") for side in ("cli", "entry"))
    assert entry == cli
    assert (tmp_path / "entry" / "renders" / "tiny" / "right" / "frame_0002.exr").exists()


def test_entry_reports_a_bad_recipe_in_one_line(tmp_path, set_up):
    python, _ = set_up
    recipe = write_recipe(tmp_path, tiny_recipe(fps="fast"))
    result = run_entry(python, recipe, "-o", tmp_path / "out")
    assert result.returncode == 2
    (line,) = result.stderr.strip().splitlines()
    assert str(recipe) in line and "fps" in line
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("blender, words", [
    ("/no/such/blender", "/no/such/blender: cannot run it: No such file or directory"),
    (sys.executable, f"{sys.executable}: not a Blender that runs Python scripts (exit status 2: "),
])
def test_setup_blender_refuses_what_is_not_a_blender_in_one_line(blender, words):
    result = blendgen("setup-blender", blender, check=False)
    assert result.returncode == 2
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith(f"blendgen: error: {words}"), line


def test_setup_blender_reports_a_failed_install_in_one_line(tmp_path):
    python = bundled_python(tmp_path / "blender-python")
    (tmp_path / "no-wheels").mkdir()
    offline = {**os.environ, "PIP_NO_INDEX": "1", "PIP_FIND_LINKS": str(tmp_path / "no-wheels")}
    result = subprocess.run([sys.executable, "-m", "blendgen", "setup-blender", "--python", python], cwd=REPO,
                            capture_output=True, text=True, env=offline)
    assert result.returncode == 2
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith(f"blendgen: error: {python}: `-I -m pip install "), line
    assert line.endswith("(exit status 1: ERROR: No matching distribution found for pyyaml>=6)"), line
    assert not imports(python, "yaml")
