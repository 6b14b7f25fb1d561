"""The command line: bad recipes stop before anything is rendered or created; overrides apply; versions,
plain help with examples; validate takes the overrides and batch recipes; progress on a terminal and in a
log, without Blender's chatter."""

import importlib.metadata
import os
import re
import select
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from blendgen import __version__
from blendgen.batch import expand
from blendgen.cli import main
from conftest import REPO, blendgen, compared_files, load_metadata, tiny_recipe, write_recipe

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
    assert result.stdout == "recipes/demo.yaml: ok (24 frames at 320x240, 8 samples, 3 drones, stereo)\n"


def test_version_names_blendgen_bpy_and_python_without_starting_blender():
    script = "import sys\nfrom blendgen.cli import main\ntry:\n    main(['--version'])\nexcept SystemExit:\n" \
             "    pass\nprint('bpy' in sys.modules)"
    result = subprocess.run([sys.executable, "-c", script], cwd=REPO, capture_output=True, text=True, check=True)
    python = ".".join(map(str, sys.version_info[:3]))
    assert result.stdout == f"blendgen {__version__} (bpy {importlib.metadata.version('bpy')}, Python {python})\n" \
                            "False\n"


@pytest.mark.parametrize("command", ["", "validate", "render", "batch", "export", "stats", "drone", "drone import"])
def test_help_is_plain_text_with_examples(capsys, command):
    with pytest.raises(SystemExit) as info:
        main([*command.split(), "--help"])
    text = capsys.readouterr().out
    assert info.value.code == 0 and text.startswith(f"usage: blendgen {command}".rstrip())
    assert not re.search(r"`|::|\*\*|\.\. ", text), text  # no RST or Markdown markup
    examples = text.split("\nexamples:\n")[1].splitlines()
    assert examples[0].startswith(f"  blendgen {command}".rstrip())


def test_validate_takes_the_render_overrides():
    result = blendgen("validate", "recipes/demo.yaml", "--frames", "4", "--resolution", "64x48", "--samples", "1")
    assert result.stdout == "recipes/demo.yaml: ok (4 frames at 64x48, 1 sample, 3 drones, stereo)\n"
    result = blendgen("validate", "recipes/demo.yaml", "--resolution", "4x48", check=False)
    assert result.returncode == 2 and result.stderr == \
        "blendgen: error: recipes/demo.yaml: overrides.resolution[0]: expected an integer in [8, 8192], got 4\n"


def test_validate_checks_every_sequence_of_a_batch_recipe(tmp_path):
    result = blendgen("validate", "recipes/batch.yaml", "recipes/demo.yaml", "--count", "20", "--seed", "1",
                      "--samples", "2")
    assert result.stdout.splitlines() == [
        "recipes/batch.yaml: ok, a batch recipe: batch_000 to batch_019 (--count 20 --seed 1) are all valid "
        "(48 frames at 320x240, 2 samples, 1 drone, mono)",
        "recipes/demo.yaml: ok (24 frames at 320x240, 2 samples, 3 drones, stereo)"]
    batch = yaml.safe_load((REPO / "recipes" / "batch.yaml").read_text())
    batch["drones"][0]["rpm"] = {"choice": [9000, -1]}  # some sequences get a bad rpm
    path = tmp_path / "bad_batch.yaml"
    path.write_text(yaml.safe_dump(batch).replace("../scenes/", f"{REPO}/scenes/"))
    bad = [r["name"] for r in expand(path, 8, seed=3) if r["drones"][0]["rpm"] == -1]
    assert 0 < len(bad) < 8
    result = blendgen("validate", path, "--count", "8", "--seed", "3", check=False)
    assert result.returncode == 2 and result.stdout == ""
    lines = result.stderr.splitlines()  # one line per bad sequence, naming it
    line = rf"blendgen: error: {path}:\d+: drones\[0\]\.rpm: expected a number in \[0, 100000\], got -1 " \
           r"\(sequence (batch_\d+) of seed 3\)"
    assert [re.fullmatch(line, text)[1] for text in lines] == bad, lines
    result = blendgen("render", "recipes/batch.yaml", "-o", tmp_path / "out", check=False)
    assert result.returncode == 2 and result.stderr == (
        "blendgen: error: recipes/batch.yaml: expected a sequence recipe, got a batch recipe (it has range: or "
        "choice: values): render it with blendgen batch recipes/batch.yaml --count N -o DIR\n")
    assert not (tmp_path / "out").exists()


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
    pigeon = {"name": "pigeon", "model": "pigeon", "flight": {"points": [[0.5, 0.8, 1.9], [0.1, 0.8, 1.8]]}}
    recipe = write_recipe(tmp_path, tiny_recipe(frames=2, resolution=[64, 48], render={"samples": 2},
                                                ground_truth={"supersample": 3}, birds=[pigeon]))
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


def on_a_terminal(*args, columns=120, timeout=300):
    """Run the blendgen command line on a pseudo-terminal, as a person would; returns (exit status, what it
    showed)."""
    import fcntl
    import pty
    import struct
    import termios

    master, terminal = pty.openpty()
    fcntl.ioctl(terminal, termios.TIOCSWINSZ, struct.pack("HHHH", 40, columns, 0, 0))
    process = subprocess.Popen([sys.executable, "-m", "blendgen", *map(str, args)], cwd=REPO, stdin=terminal,
                               stdout=terminal, stderr=terminal)
    os.close(terminal)
    shown, deadline = b"", time.monotonic() + timeout
    while time.monotonic() < deadline:
        if select.select([master], [], [], 1)[0]:
            try:
                data = os.read(master, 1 << 16)
            except OSError:  # EIO: every process that had the terminal is gone
                break
            if not data:
                break
            shown += data
    os.close(master)
    return process.wait(timeout=10), shown.decode()


def logged_lines(root: Path) -> set[str]:
    """Every line that the units wrote into their logs: Blender's output and blendgen's own, kept there."""
    lines = set()
    for log in (root / "logs").glob("*.log"):
        lines |= {line.strip() for line in log.read_text().splitlines() if line.strip()}
    return lines


@pytest.mark.render
def test_progress_on_a_terminal_is_a_live_bar_without_blender_output(tmp_path):
    recipe = write_recipe(tmp_path, tiny_recipe(name="bar", frames=3, resolution=[32, 24], render={"samples": 1}))
    status, shown = on_a_terminal("render", recipe, "-o", tmp_path / "out")
    assert status == 0, shown
    states = [s.strip() for s in re.split(r"[\r\n]+", shown) if s.strip()]  # each redraw of the bar, each message
    bars = [s for s in states if re.match(r"\d+%\|.*\| rendered", s)]
    assert len(bars) >= 4 and "\r" in shown  # redrawn in place
    assert any(re.search(r"\| rendered 1/3 \([\d.]+ s/frame\), exported 0/3, units 0/2, ETA \d+:\d\d:\d\d$", bar)
               for bar in bars), bars
    assert re.fullmatch(r"100%\|.*\| rendered 3/3 \([\d.]+ s/frame\), exported 3/3 \([\d.]+ s/frame\), "
                        r"units 2/2, ETA 0:00:00", bars[-1]), bars[-1]
    assert any(re.fullmatch(r"render bar 1-3: done in [\d.]+ s on the CPU", s) for s in states)
    logged = logged_lines(tmp_path / "out")
    assert any("Saved" in line for line in logged)  # Blender spoke, into the log
    assert not [s for s in states if s in logged or any(line in s for line in logged)]


def write_textured_environment(path: Path) -> Path:
    """A user .blend environment whose backdrop has an image texture with a missing file."""
    import bpy

    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.data.scenes.new("studio")
    material = bpy.data.materials.new("backdrop")
    if bpy.app.version < (5, 0, 0):
        material.use_nodes = True
    texture = material.node_tree.nodes.new("ShaderNodeTexImage")
    texture.image = bpy.data.images.new("wood", 4, 4)
    texture.image.source, texture.image.filepath = "FILE", "//textures/wood.png"
    material.node_tree.links.new(texture.outputs["Color"],
                                 material.node_tree.nodes["Principled BSDF"].inputs["Base Color"])
    mesh = bpy.data.meshes.new("backdrop")
    mesh.from_pydata([(-20, 6, -5), (20, 6, -5), (20, 6, 15), (-20, 6, 15)], [], [(0, 1, 2, 3)])
    mesh.materials.append(material)
    scene.collection.objects.link(bpy.data.objects.new("backdrop", mesh))
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    bpy.ops.wm.read_factory_settings(use_empty=True)
    return path


@pytest.mark.render
def test_progress_in_a_log_is_plain_lines_and_blender_warnings_in_blendgen_words(tmp_path):
    environment = write_textured_environment(tmp_path / "environment.blend")
    recipe = write_recipe(tmp_path, tiny_recipe(name="log", frames=2, resolution=[32, 24], render={"samples": 1},
                                                scene={"kind": "blend", "file": str(environment)}))
    result = blendgen("render", recipe, "-o", tmp_path / "out")
    lines = result.stderr.splitlines()
    assert "\r" not in result.stderr and "\x1b" not in result.stderr
    assert f"blendgen: warning: image 'wood' is missing its file {tmp_path}/textures/wood.png: it renders " \
           "magenta (render log 1-2)" in lines
    frames = [line for line in lines if re.fullmatch(r"(render log 1-2|export log): frame \d in [\d.]+ s; rendered "
                                                     r"\d/2 .*, exported \d/2.*, units \d/2, ETA \d+:\d\d:\d\d", line)]
    assert [f.split(" in ")[0] for f in frames] == ["render log 1-2: frame 1", "render log 1-2: frame 2",
                                                    "export log: frame 1", "export log: frame 2"], lines
    logged = logged_lines(tmp_path / "out")
    assert any("wood.png" in line for line in logged)  # Blender's own words about it, kept in the log
    assert not [line for line in lines if line.strip() in logged]
    result = blendgen("export", tmp_path / "out")  # the export command reports its frames the same way
    assert re.findall(r"^export log: frame (\d) in [\d.]+ s; exported \d/2 .*, units \d/1, ETA \d+:\d\d:\d\d$",
                      result.stderr, re.MULTILINE) == ["1", "2"], result.stderr


def test_progress_weighs_each_kind_of_frame_and_takes_back_failed_units():
    import io

    from blendgen.orchestrate.progress import Progress
    from blendgen.orchestrate.units import Unit

    render, export = Unit("render", "a", 1, 4), Unit("export", "a")
    progress = Progress({render: 4, export: 4}, io.StringIO())
    for frame in (1, 2):
        progress.frame(render, frame, 2.0)
    progress.started = time.monotonic() - 4.0  # 4 s so far for 2 frames of 2 s
    # left: 2 renders of 2 s and 4 exports, as dear as renders until one is timed: 12 s of work for 4 done in 4 s
    assert progress.summary() == "rendered 2/4 (2.00 s/frame), exported 0/4, units 0/2, ETA 0:00:12"
    progress.frame(render, 3, 2.0)
    progress.frame(render, 4, 2.0)
    progress.frame(export, 1, 0.5)
    assert progress.summary().startswith("rendered 4/4 (2.00 s/frame), exported 1/4 (0.50 s/frame), units 1/2, ")
    progress.fail(export)
    assert progress.summary() == "rendered 4/4 (2.00 s/frame), units 1/1, 1 failed, ETA 0:00:00"
    assert progress.stream.getvalue().splitlines()[0].startswith("render a 1-4: frame 1 in 2.00 s; rendered 1/4")
