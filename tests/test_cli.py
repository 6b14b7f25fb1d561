"""The command line: bad recipes stop before anything is rendered or created; overrides apply."""

from pathlib import Path

import pytest

from conftest import blendgen, compared_files, load_metadata, tiny_recipe, write_recipe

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


@pytest.mark.render
def test_export_of_an_incomplete_render_fails_in_one_line_before_writing(tmp_path, tiny_render):
    import shutil

    _, render_dir = tiny_render
    copy = tmp_path / "renders" / "tiny"
    shutil.copytree(render_dir, copy)
    (copy / "right" / "frame_0003.exr").unlink()
    result = blendgen("export", tmp_path, check=False)
    assert result.returncode == 2
    (line,) = result.stderr.strip().splitlines()
    assert "right/frame_0003.exr: missing" in line
    assert not (tmp_path / "training").exists()


@pytest.mark.render
def test_same_recipe_and_seed_give_the_same_bytes(tmp_path):
    recipe = write_recipe(tmp_path, tiny_recipe(frames=2, resolution=[64, 48], render={"samples": 2},
                                                ground_truth={"supersample": 3}))
    for run in ("a", "b"):
        blendgen("render", recipe, "-o", tmp_path / run)
    a, b = (compared_files(tmp_path / run) for run in ("a", "b"))
    assert sorted(a) == sorted(b)
    assert {Path(name).suffix for name in a} >= {".png", ".exr", ".json", ".npz", ".flo", ".flo5", ".dsp5"}
    assert not [name for name in a if a[name] != b[name]]


@pytest.mark.render
def test_gpu_request_renders_on_a_gpu_or_falls_back_to_the_cpu_with_a_warning(tmp_path):
    recipe = write_recipe(tmp_path, tiny_recipe(frames=2, resolution=[32, 24], render={"samples": 1, "device": "gpu"}))
    result = blendgen("render", recipe, "-o", tmp_path / "out", "--no-export")
    warned = "warning: render.device is 'gpu' but no GPU is available; rendering on the CPU" in result.stderr
    if "render tiny 1-2: done in " in result.stderr and " s on the CPU" in result.stderr:
        assert warned
    else:
        assert " s on the GPU (" in result.stderr and not warned
    assert (tmp_path / "out" / "renders" / "tiny" / "right" / "frame_0002.exr").exists()
