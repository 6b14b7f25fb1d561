"""The command line: bad recipes stop before anything is rendered or created; overrides apply."""

import pytest

from conftest import blendgen, load_metadata, tiny_recipe, write_recipe

BAD = {
    "unknown key": (dict(fsp=24), "unknown key 'fsp' (did you mean 'fps'?)"),
    "wrong type": (dict(frames="many"), "frames"),
    "out of range": (dict(resolution=[4, 240]), "resolution[0]"),
    "missing file": (dict(drones=[{"name": "a", "flight": {"path": "nowhere.yaml"}}]), "nowhere.yaml"),
    "exclusive keys": (dict(camera={"fov": 60, "focal_length": 20}), "camera"),
}


@pytest.mark.parametrize("kind", sorted(BAD))
def test_bad_recipe_gives_one_line_and_no_output_folder(tmp_path, kind):
    changes, expected = BAD[kind]
    recipe = write_recipe(tmp_path, tiny_recipe(**changes))
    for command in (["validate", recipe], ["render", recipe, "-o", tmp_path / "out"]):
        result = blendgen(*command, check=False)
        assert result.returncode == 2
        (line,) = result.stderr.strip().splitlines()
        assert line.startswith(f"blendgen: error: {recipe}:") and expected in line
    assert not (tmp_path / "out").exists()


def test_validate_accepts_the_demo():
    result = blendgen("validate", "recipes/demo.yaml")
    assert "recipes/demo.yaml: ok" in result.stdout


@pytest.mark.render
def test_preview_overrides(tmp_path):
    recipe = write_recipe(tmp_path, tiny_recipe())
    blendgen("render", recipe, "-o", tmp_path / "out", "--frames", "2", "--resolution", "40x30",
             "--samples", "1", "--no-export")
    meta = load_metadata(tmp_path / "out" / "renders" / "tiny")
    assert meta["frame_count"] == 2 and len(meta["frames"]) == 2 and meta["resolution"] == [40, 30]
    assert meta["recipe"]["render"]["samples"] == 1
    assert sorted(p.name for p in (tmp_path / "out" / "renders" / "tiny" / "left").iterdir()) == [
        "frame_0001.exr", "frame_0001.png", "frame_0002.exr", "frame_0002.png"]
