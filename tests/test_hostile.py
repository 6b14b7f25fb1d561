"""Hostile input and broken outputs: one error line and exit status 2, nothing created, nothing written
outside the output root, no silent corruption, no scripts carried from user files."""

import contextlib
import io
import json
import resource
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from blendgen import cli
from conftest import REPO, blendgen, load_metadata, tiny_recipe, write_recipe
from hostile import BASE, dump, generated_cases, listed_cases

SECONDS = 30  # per validation case: a hang guard (a loaded machine takes seconds for the deepest nesting)


def tree(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): (p.read_bytes() if p.is_file() else b"<dir>")
            for p in sorted(folder.rglob("*"))}


class Timeout(Exception):
    pass


def run_case(folder: Path, files: dict, argv: list[str]):
    """(exit status, stdout, stderr) of blendgen in this process, and check nothing was created."""
    folder.mkdir(parents=True, exist_ok=True)
    for name, content in files.items():
        (folder / name).parent.mkdir(parents=True, exist_ok=True)
        (folder / name).write_bytes(content if isinstance(content, bytes) else content.encode())
    before = tree(folder)
    out, err = io.StringIO(), io.StringIO()

    def alarm(signum, frame):
        raise Timeout

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(SECONDS)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                status = cli.main([a.replace("{dir}", str(folder)) for a in argv])
            except SystemExit as e:
                status = e.code
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    assert tree(folder) == before, "something was created or changed"
    return status, out.getvalue(), err.getvalue()


def one_error_line(stderr: str) -> str:
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert lines[0].startswith("blendgen: error: ") and "Traceback" not in stderr
    return lines[0]


@pytest.mark.parametrize("name, files, argv", list(listed_cases()), ids=lambda v: v if isinstance(v, str) else "")
def test_listed_hostile_inputs_end_in_one_line_before_anything_is_made(tmp_path, name, files, argv):
    status, _, stderr = run_case(tmp_path / "case", files, argv)
    assert status == 2, (name, stderr)
    one_error_line(stderr)


def test_generated_hostile_recipes_never_crash_hang_or_create(tmp_path):
    problems = []
    for k, (name, files, argv) in enumerate(generated_cases(300, seed=11)):
        try:
            status, _, stderr = run_case(tmp_path / f"case{k}", files, argv)
            if status == 2:
                one_error_line(stderr)
            elif status != 0:
                problems.append(f"{name}: exit {status}: {stderr[-300:]}")
        except (AssertionError, Timeout) as e:
            problems.append(f"{name}: {type(e).__name__} {e}")
    assert not problems, "\n".join(problems[:10])


# the cases that used to fail inside Blender: caught before it starts, through the real command line
BEFORE_BLENDER = {
    "fps 1e300": {**BASE, "fps": 1e300},
    "points 1e30": {**BASE, "drones": [{"name": "a", "flight": {"points": [[0, 0, 0], [1e30, 0, 0]]}}]},
    "300-character name": {**BASE, "name": "n" * 300},
    "speed the path cannot hold": {**BASE, "frames": 100, "drones": [
        {"name": "a", "flight": {"points": [[0, 0, 1], [3, 0, 1]], "speed": 3.0}}]},
}


@pytest.mark.render
@pytest.mark.parametrize("name", sorted(BEFORE_BLENDER))
def test_what_blender_would_reject_stops_the_render_command_first(tmp_path, name):
    recipe = tmp_path / "r.yaml"
    recipe.write_text(dump(BEFORE_BLENDER[name]))
    result = blendgen("render", recipe, "-o", tmp_path / "out", check=False)
    assert result.returncode == 2
    one_error_line(result.stderr)
    assert not (tmp_path / "out").exists()


# --- broken outputs ----------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    folder = tmp_path_factory.mktemp("rendered")
    recipe = write_recipe(folder, tiny_recipe(frames=3, resolution=[32, 24], render={"samples": 1}))
    blendgen("render", recipe, "-o", folder / "out")
    return folder / "out"


def copy_dataset(rendered, folder):
    shutil.copytree(rendered, folder, symlinks=True)
    return folder


def export_refuses(root, *expected):
    before = tree(root)
    result = blendgen("export", root, check=False)
    assert result.returncode == 2
    line = one_error_line(result.stderr)
    assert all(text in line for text in expected), line
    assert tree(root) == before  # the existing dataset is unchanged
    return line


@pytest.mark.render
def test_frames_of_another_resolution_are_refused(rendered, tmp_path):
    root = copy_dataset(rendered, tmp_path / "mixed")
    recipe = write_recipe(tmp_path, tiny_recipe(frames=3, resolution=[40, 30], render={"samples": 1}))
    blendgen("render", recipe, "-o", tmp_path / "other", "--no-export")
    shutil.copy(tmp_path / "other" / "renders" / "tiny" / "left" / "frame_0002.png",
                root / "renders" / "tiny" / "left" / "frame_0002.png")
    export_refuses(root, "left/frame_0002.png: 40x30 px, but the metadata says 32x24")


@pytest.mark.render
def test_stale_frames_beside_a_render_are_refused(rendered, tmp_path):
    root = copy_dataset(rendered, tmp_path / "stale")
    shutil.copy(root / "renders" / "tiny" / "right" / "frame_0003.exr", root / "renders" / "tiny" / "right" /
                "frame_0004.exr")
    export_refuses(root, "right/frame_0004.exr: not a file of this render (3 frames")


@pytest.mark.render
def test_a_frame_being_rendered_beside_a_render_is_no_stale_frame(rendered, tmp_path):
    root = copy_dataset(rendered, tmp_path / "writing")
    writing = root / "renders" / "tiny" / "left" / ".frame_0004.tmp-1a2b3c4d.exr"  # a render of more frames
    shutil.copy(root / "renders" / "tiny" / "left" / "frame_0003.exr", writing)  # writes it meanwhile
    blendgen("export", root)
    assert writing.is_file()  # the export leaves the writer's file alone


@pytest.mark.render
def test_a_truncated_exr_is_refused(rendered, tmp_path):
    root = copy_dataset(rendered, tmp_path / "truncated")
    exr = root / "renders" / "tiny" / "left" / "frame_0003.exr"
    exr.write_bytes(exr.read_bytes()[:-100])
    export_refuses(root, "left/frame_0003.exr: incomplete")


@pytest.mark.render
def test_broken_or_hostile_metadata_is_refused(rendered, tmp_path):
    root = copy_dataset(rendered, tmp_path / "meta")
    path = root / "renders" / "tiny" / "metadata.json"
    good = json.loads(path.read_text())
    for text, expected in (("{not json", "unreadable"),
                           (json.dumps({**good, "sequence": "../../x"}), "sequence: expected 'tiny'"),
                           (json.dumps({k: v for k, v in good.items() if k != "fps"}), "fps: expected this key"),
                           (json.dumps({**good, "resolution": [32, "24"]}), "resolution: expected a list of 2"),
                           (json.dumps({**good, "views": ["left", "../up"]}), "views: expected")):
        path.write_text(text)
        export_refuses(root, str(path), expected)
    assert not (tmp_path / "x").exists() and not (root.parent / "mot").exists()


@pytest.mark.render
def test_links_planted_in_the_output_tree_are_never_written_through(rendered, tmp_path):
    outside = tmp_path / "outside"
    outside.mkdir()
    root = copy_dataset(rendered, tmp_path / "linked")
    shutil.rmtree(root / "training" / "flow")
    (root / "training" / "flow").symlink_to(outside, target_is_directory=True)
    result = blendgen("export", root, check=False)
    assert result.returncode == 2 and "outside the output root" in one_error_line(result.stderr)
    assert not list(outside.iterdir())
    # a render folder linked out of the root: the render refuses too
    root2 = tmp_path / "linked_render"
    (root2 / "renders").mkdir(parents=True)
    (root2 / "renders" / "tiny").symlink_to(outside, target_is_directory=True)
    recipe = write_recipe(tmp_path, tiny_recipe(frames=2, resolution=[32, 24], render={"samples": 1}))
    result = blendgen("render", recipe, "-o", root2, check=False)
    assert result.returncode != 0 and "outside the output root" in result.stderr
    assert not list(outside.iterdir())


@pytest.mark.render
def test_a_full_disk_stops_the_run_in_one_line_with_no_partial_file(rendered, tmp_path):
    root = copy_dataset(rendered, tmp_path / "full")
    before = tree(root)
    from targets import write_target_library

    library = write_target_library(tmp_path / "box.blend")  # small: no drones.blend of built-in models
    big = write_recipe(tmp_path, tiny_recipe(name="big", frames=2, resolution=[640, 480], render={"samples": 4},
                                             scene={"kind": "field"}, drones=[
                                                 {"name": "box", "library": str(library), "collection": "target",
                                                  "flight": {"points": [[0, 0, 1.5], [0.2, 0, 1.5]]}}]))
    limit = 400_000  # bytes per file: the .blend and metadata files fit, a 640x480 EXR does not

    def small_files():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    result = subprocess.run([sys.executable, "-m", "blendgen", "render", str(big), "-o", str(root)],
                            capture_output=True, text=True, preexec_fn=small_files, cwd=REPO)
    assert result.returncode == 2, result.stderr
    errors = [line for line in result.stderr.splitlines() if line.startswith("blendgen: error: ")]
    assert len(errors) == 1 and "is the disk full?" in errors[0], result.stderr
    failed = Path(errors[0].split(": ")[3])  # "blendgen: error: render big 1-2: PATH: ..."
    assert failed.is_relative_to(root / "renders" / "big") and not failed.exists()  # (a 640x480 EXR, or the
    assert not [p for p in root.rglob("*") if ".tmp-" in p.name or p.name.endswith(".blend@")]  # .blend in 4.5)
    assert {k: v for k, v in tree(root).items() if not k.startswith(("renders/big", "logs/", "manifest"))} == \
        {k: v for k, v in before.items() if not k.startswith(("logs/", "manifest"))}


@pytest.mark.render
def test_a_user_blend_never_runs_its_scripts_and_scene_blend_carries_none(tmp_path):
    import bpy

    marker = tmp_path / "ran"
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.name = "room"
    mesh = bpy.data.meshes.new("wall")
    mesh.from_pydata([(-5, 4, -2), (5, 4, -2), (5, 4, 4), (-5, 4, 4)], [], [(0, 1, 2, 3)])
    wall = bpy.data.objects.new("wall", mesh)
    scene.collection.objects.link(wall)
    text = bpy.data.texts.new("startup.py")
    text.write(f"open({str(marker)!r}, 'w').write('text')\n")
    text.use_module = True  # registered: runs when a Blender with auto-run opens the file
    driver = wall.driver_add("location", 0).driver
    driver.type = "SCRIPTED"
    driver.expression = f"__import__('pathlib').Path({str(marker)!r}).write_text('driver') or 0"
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "room.blend"))
    bpy.ops.wm.read_factory_settings(use_empty=True)
    recipe = write_recipe(tmp_path, tiny_recipe(name="room", frames=2, resolution=[32, 24], render={"samples": 1},
                                                scene={"kind": "blend", "file": str(tmp_path / "room.blend")}))
    blendgen("render", recipe, "-o", tmp_path / "out", "--no-export")
    assert not marker.exists()
    bpy.ops.wm.open_mainfile(filepath=str(tmp_path / "out" / "renders" / "room" / "scene.blend"))
    assert len(bpy.data.texts) == 0
    assert all(o.animation_data is None or len(o.animation_data.drivers) == 0 for o in bpy.data.objects)
    assert "wall" in bpy.data.objects and load_metadata(tmp_path / "out" / "renders" / "room")["frame_count"] == 2
    bpy.ops.wm.read_factory_settings(use_empty=True)
    assert not marker.exists()
