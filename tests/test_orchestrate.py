"""Datasets at scale: parallel workers, a real two-node Ray cluster, resume after SIGKILL (frame by frame),
one long sequence cut over several workers, Ctrl-C during a Cycles render, a worker killed mid-unit,
changed recipes, failures of bad input and of blendgen's own code, the progress view and the run log."""

import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from blendgen.orchestrate import worker
from blendgen.orchestrate.units import Unit, export_ahead, render_units, stretches
from conftest import blendgen, compared_files, default_blender_only, tiny_recipe, write_recipe

pytestmark = pytest.mark.render

BATCH = {
    "name": "mix", "fps": 10, "frames": 3, "resolution": [48, 36], "render": {"samples": 1},
    "scene": {"kind": "empty", "objects": [{"shape": "plane", "size": [8, 6, 0], "position": [0, 5, 1.5],
                                            "rotation": [90, 0, 0]}]},
    "camera": {"fov": 60, "baseline": 0.1, "position": [0, 0, 1.5], "look_at": [0, 5, 1.5]},
    "drones": [{"name": "a", "model": {"choice": ["micro_quad", "large_quad"]}, "rpm": {"range": [4000, 9000]},
                "flight": {"points": [[{"range": [-0.6, 0.0]}, 2, 1.5], [{"range": [0.1, 0.6]}, 2.2, 1.6]]}}],
}


@pytest.fixture(scope="module")
def batch_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("batch") / "mix.yaml"
    path.write_text(yaml.safe_dump(BATCH, sort_keys=False))
    return path


def command(batch_file, out, *extra, count=3):
    return [sys.executable, "-m", "blendgen", "batch", str(batch_file), "--count", str(count), "--seed", "4",
            "-o", str(out), *map(str, extra)]


@pytest.fixture(scope="module")
def uninterrupted(batch_file, tmp_path_factory):
    out = tmp_path_factory.mktemp("one") / "out"
    result = subprocess.run(command(batch_file, out, "--workers", 1), capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return out, result


def events(out):
    return [json.loads(line) for line in (out / "logs" / "run.jsonl").read_text().splitlines()]


# Every process this test session starts inherits the mark, so workers_running sees this session's
# workers only, not those of another test run on the same machine.
os.environ.setdefault("BLENDGEN_TEST_SESSION", str(os.getpid()))
SESSION = f"BLENDGEN_TEST_SESSION={os.environ['BLENDGEN_TEST_SESSION']}"


def workers_running():
    """Process ids of this test session's blendgen workers that are still alive."""
    listing = subprocess.run(["pgrep", "-f", "blendgen.orchestrate.worker"], capture_output=True, text=True)
    mine = []
    for pid in listing.stdout.split():
        try:
            environ = Path(f"/proc/{pid}/environ").read_bytes().decode(errors="replace").split("\0")
        except OSError:  # it ended meanwhile
            continue
        if SESSION in environ:
            mine.append(pid)
    return mine


def wait_for(predicate, timeout=120):
    deadline = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < deadline
        time.sleep(0.05)


def test_one_progress_view_a_run_log_and_blender_kept_quiet(uninterrupted):
    out, result = uninterrupted
    lines = result.stderr.splitlines()
    assert any(line.startswith("render mix_000 1-3: frame 1 in ") and re.search(r" ETA \d+:\d\d:\d\d$", line)
               for line in lines)
    assert any(line.startswith("export mix_000: frame 3 in ") for line in lines)  # exports report frames too
    assert not any(line.startswith(("Fra:", "Info:", "Saved")) for line in result.stdout.splitlines() + lines)
    assert "Info: Saved copy as" in (out / "logs" / "render_mix_000_0001-0003.log").read_text()  # Blender, here
    log = events(out)
    for unit in ("render mix_000 1-3", "render mix_001 1-3", "render mix_002 1-3", "export mix_002"):
        start, = [e for e in log if e["unit"] == unit and e["event"] == "start"]
        end, = [e for e in log if e["unit"] == unit and e["event"] == "end"]
        done, = [e for e in log if e["unit"] == unit and e["event"] == "done"]
        assert start["host"] and start["pid"] > 0 and done["device"] == "CPU" and end["seconds"] > 0
    order = [(e["unit"], e["event"]) for e in log]
    # a sequence's export starts as soon as its render is done, before the next renders finish
    assert order.index(("export mix_000", "start")) < order.index(("render mix_002 1-3", "end"))


def test_a_finished_run_skips_everything(uninterrupted, batch_file):
    out, _ = uninterrupted
    before = len(events(out))
    tic = time.monotonic()
    result = subprocess.run(command(batch_file, out), capture_output=True, text=True)
    assert result.returncode == 0 and "every unit is done already" in result.stderr
    assert len(events(out)) == before and time.monotonic() - tic < 20


@default_blender_only
def test_two_workers_and_a_two_node_ray_cluster_give_the_same_bytes(uninterrupted, batch_file, tmp_path):
    from ray.cluster_utils import Cluster

    reference = compared_files(uninterrupted[0])
    assert any(name.endswith(".flo") for name in reference) and any(name.endswith(".png") for name in reference)
    result = subprocess.run(command(batch_file, tmp_path / "two", "--workers", 2), capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert compared_files(tmp_path / "two") == reference
    cluster = Cluster(initialize_head=True, head_node_args={"num_cpus": 1})
    try:
        cluster.add_node(num_cpus=1)
        cluster.wait_for_nodes()
        result = subprocess.run(command(batch_file, tmp_path / "ray", "--cluster", cluster.address),
                                capture_output=True, text=True)
    finally:
        cluster.shutdown()
    assert result.returncode == 0, result.stderr
    assert compared_files(tmp_path / "ray") == reference


@default_blender_only
def test_sigkill_at_random_points_then_resume_gives_the_uninterrupted_dataset(uninterrupted, batch_file, tmp_path):
    out = tmp_path / "killed"
    rng = random.Random(8)
    for _ in range(3):
        process = subprocess.Popen(command(batch_file, out, "--chunk", 1), stdout=subprocess.DEVNULL,
                                   stderr=subprocess.DEVNULL)
        time.sleep(rng.uniform(1.0, 5.0))
        process.kill()  # SIGKILL: no handler runs
        process.wait()
        wait_for(lambda: not workers_running(), timeout=10)  # the workers die with the orchestrator
    result = subprocess.run(command(batch_file, out, "--chunk", 1), capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    resumed, reference = compared_files(out), compared_files(uninterrupted[0])
    assert sorted(resumed) == sorted(reference)
    assert not [name for name in reference if resumed[name] != reference[name]]


@default_blender_only
def test_ctrl_c_during_a_cycles_render_stops_within_seconds_and_the_next_run_resumes(tmp_path):
    recipe = write_recipe(tmp_path, tiny_recipe(  # ~3 s a frame: many samples of a sunlit field
        name="slow", frames=2, resolution=[240, 180], render={"samples": 2000}, scene={"kind": "field"},
        camera={"fov": 60, "baseline": None, "position": [0, -2.5, 1.5], "look_at": [0, 0, 1.5]}))
    out = tmp_path / "out"
    run = [sys.executable, "-m", "blendgen", "render", str(recipe), "-o", str(out), "--chunk", "1"]
    process = subprocess.Popen(run, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    log = out / "logs" / "render_slow_0002-0002.log"
    wait_for(lambda: log.is_file() and "blendgen: slow: " in log.read_text())  # built: frame 2 renders now
    time.sleep(0.5)
    tic = time.monotonic()
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=30)
    assert process.returncode == 130 and time.monotonic() - tic < 5
    assert "interrupted" in stderr and not workers_running()
    assert not [p for p in out.rglob("*") if ".tmp-" in p.name or p.name.endswith(".blend@")]
    assert (out / "renders" / "slow" / "left" / "frame_0001.png").is_file()
    assert not (out / "renders" / "slow" / "left" / "frame_0002.png").exists()
    assert subprocess.run(run, capture_output=True).returncode == 0  # the same command resumes
    starts = [e["unit"] for e in events(out) if e["event"] == "start"]
    assert starts.count("render slow 1-1") == 1 and starts.count("render slow 2-2") == 2
    assert (out / "training" / "flow" / "slow" / "frame_0001.flo").is_file()


def test_a_worker_killed_mid_unit_is_retried_and_the_batch_completes(uninterrupted, batch_file, tmp_path):
    out = tmp_path / "retried"
    process = subprocess.Popen(command(batch_file, out, "--workers", 1, count=2), stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL)
    wait_for(lambda: (out / "logs" / "run.jsonl").is_file() and any(e["event"] == "start" for e in events(out)))
    victim = next(e for e in events(out) if e["event"] == "start")
    os.kill(victim["pid"], signal.SIGKILL)
    assert process.wait(timeout=120) == 0
    log = events(out)
    assert [e["attempt"] for e in log if e["unit"] == victim["unit"] and e["event"] == "start"] == [1, 2]
    retry, = [e for e in log if e["unit"] == victim["unit"] and e["event"] == "retry"]
    assert retry["status"] == -signal.SIGKILL and retry["log"].endswith(".log")
    reference = {k: v for k, v in compared_files(uninterrupted[0]).items() if "mix_002" not in k}
    assert {k: v for k, v in compared_files(out).items() if k.startswith(("renders", "training"))} == \
        {k: v for k, v in reference.items() if k.startswith(("renders", "training"))}


@default_blender_only
def test_a_changed_recipe_is_refused_in_one_line_and_overwrite_renders_it_without_stale_files(tmp_path):
    out = tmp_path / "out"
    three = tiny_recipe(frames=3, resolution=[32, 24], render={"samples": 1})
    blendgen("render", write_recipe(tmp_path, three), "-o", out)
    two = write_recipe(tmp_path, {**three, "frames": 2})
    result = blendgen("render", two, "-o", out, check=False)
    assert result.returncode == 2
    (line,) = result.stderr.strip().splitlines()
    assert line == f"blendgen: error: {out / 'renders' / 'tiny'}: already rendered from a different recipe; " \
                   "use --overwrite to render it again"
    blendgen("render", two, "-o", out, "--overwrite")
    assert json.loads((out / "renders" / "tiny" / "metadata.json").read_text())["frame_count"] == 2
    assert not list(out.rglob("frame_0003.*")) and not list(out.rglob("*_frame_0003.*"))
    assert (out / "training" / "flow" / "tiny" / "frame_0001.flo").is_file()


@default_blender_only
def test_a_unit_that_fails_on_bad_input_is_reported_not_retried_and_the_others_go_on(tmp_path):
    from targets import write_target_library

    library = write_target_library(tmp_path / "lib.blend")
    good = write_recipe(tmp_path, tiny_recipe(name="good", frames=2, resolution=[32, 24], render={"samples": 1}))
    bad_drones = [{"name": "x", "library": str(library), "collection": "nothere",
                   "flight": {"points": [[0, 0, 1.5], [0.1, 0, 1.5]]}}]
    bad = write_recipe(tmp_path, tiny_recipe(name="bad", frames=2, resolution=[32, 24], drones=bad_drones))
    alone = blendgen("render", bad, "-o", tmp_path / "alone", check=False)
    assert alone.returncode == 1 and not (tmp_path / "alone").exists()  # a failed first render leaves nothing
    result = blendgen("render", bad, good, "-o", tmp_path / "out", check=False)
    assert result.returncode == 1
    line, = [line for line in result.stderr.splitlines() if "bad" in line]  # one line, with its reason
    assert line.startswith("blendgen: error: render bad 1-2: ") and "no collection 'nothere'" in line
    assert (tmp_path / "out" / "training" / "clean" / "good" / "frame_0002.png").is_file()
    assert [e["attempt"] for e in events(tmp_path / "out") if e["unit"] == "render bad 1-2"
            and e["event"] == "start"] == [1]


def test_verbose_shows_blenders_output(tmp_path):
    recipe = write_recipe(tmp_path, tiny_recipe(frames=2, resolution=[32, 24], render={"samples": 1}))
    result = blendgen("render", recipe, "-o", tmp_path / "out", "--verbose", "--no-export")
    assert "Info: Saved copy as" in result.stderr
    assert not (tmp_path / "out" / "logs" / "render_tiny_0001-0002.log").exists()


def test_run_options_are_checked_in_one_line(tmp_path):
    recipe = write_recipe(tmp_path, tiny_recipe())
    for bad in (["--workers", "0"], ["--chunk", "x"]):
        result = blendgen("render", recipe, "-o", tmp_path / "out", *bad, check=False)
        assert result.returncode == 2 and "expected an integer >= 1" in result.stderr
    assert not (tmp_path / "out").exists()


LONG = tiny_recipe(name="long", frames=24, resolution=[32, 24], render={"samples": 1})
LONG["drones"] = [d for d in LONG["drones"] if "speed" not in d["flight"]]  # bravo's path is 0.96 s long
REPORTED = re.compile(r"^render long \d+-\d+: frame (\d+) in ", re.MULTILINE)
EXPORTED = re.compile(r"^export long(?: \d+-\d+)?: frame (\d+) in ", re.MULTILINE)


@pytest.fixture(scope="module")
def long_sequence(tmp_path_factory):
    """A 24-frame sequence rendered and exported by one worker: its recipe, the dataset's bytes and root."""
    folder = tmp_path_factory.mktemp("long")
    recipe = write_recipe(folder, LONG)
    blendgen("render", recipe, "-o", folder / "one", "--workers", 1)
    return recipe, compared_files(folder / "one"), folder / "one"


def run_killed(argv, out, after, may_finish=False):
    """Run a blendgen command and SIGKILL it once it has reported ``after`` rendered frames (0: once the
    sequence's own files are written, before its first frame; None: let it finish); its reported rendered
    and exported frames, and whether it was killed. ``may_finish``: it may end first, with nothing left."""
    process = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    frames, exported = [], []
    if after == 0:
        wait_for(lambda: (out / "renders" / "long" / "scene.blend").is_file())
        process.kill()
    for line in process.stderr if after != 0 else ():
        frames += [int(f) for f in REPORTED.findall(line)]
        exported += [int(f) for f in EXPORTED.findall(line)]
        if after is not None and len(frames) >= after:
            process.kill()  # SIGKILL: no handler runs
            break
    rest = process.stderr.read()  # printed before it died
    frames += [int(f) for f in REPORTED.findall(rest)]
    exported += [int(f) for f in EXPORTED.findall(rest)]
    status = process.wait()
    assert status == (0 if after is None else -signal.SIGKILL) or (may_finish and status == 0)
    killed = status == -signal.SIGKILL
    wait_for(lambda: not workers_running(), timeout=30)  # they die with it (Ray's: when Ray sees the driver go)
    return frames, exported, killed


@pytest.mark.parametrize("workers", [1, pytest.param(2, marks=default_blender_only),
                                     pytest.param("ray", marks=default_blender_only)])
def test_sigkill_at_random_frames_then_resume_renders_only_the_missing_frames_and_the_same_bytes(
        long_sequence, tmp_path, workers):
    recipe, reference, _ = long_sequence
    out = tmp_path / "out"
    argv = [sys.executable, "-m", "blendgen", "render", str(recipe), "-o", str(out)]
    cluster = None
    if workers == "ray":
        from ray.cluster_utils import Cluster

        cluster = Cluster(initialize_head=True, head_node_args={"num_cpus": 1})
        cluster.add_node(num_cpus=1)
        cluster.wait_for_nodes()
        argv += ["--cluster", cluster.address]
    else:
        argv += ["--workers", str(workers)]
    in_flight = 2 if workers == "ray" else workers  # frames being rendered at once
    rng = random.Random(f"kill {workers}")
    kills = [0, rng.randint(2, 7), rng.randint(10, 16)] if workers == 1 else [rng.randint(2, 9), rng.randint(12, 17)]
    if workers == "ray":  # Ray's workers outlive a killed driver for as long as Ray takes to see it go (seconds
        kills[1] = rng.randint(2, 5)  # under load): they may have finished the frames a later kill waits for
    reported, shown, killed = [], [], 0
    try:
        for after in kills + [None]:
            frames, exported, was_killed = run_killed(argv, out, after, may_finish=workers == "ray")
            assert not set(frames) & set(reported), "a frame rendered already was rendered again"
            assert not set(exported) & set(shown), "a frame exported already was exported again"
            reported += frames
            shown += exported
            killed += was_killed
            if not was_killed:
                break
    finally:
        if cluster is not None:
            cluster.shutdown()
    left = 24 - (len(reported) - len(frames))  # frames not reported before the last run
    # it rendered them all, but those that a killed run finished and had no time to report (they were found
    # complete on disk): at most the frames in flight at each kill. Ray's workers go on until Ray sees the
    # driver go, so under load they may finish more; the byte comparison below holds those to be complete.
    assert len(frames) <= left
    if workers != "ray":
        assert killed == len(kills) and left - in_flight * killed <= len(frames)
    # every frame exported once, but those recorded by a killed run that had no time to show them
    assert killed >= 1 and len(set(shown)) == len(shown) >= 24 - killed
    assert compared_files(out) == reference  # no stray file either (e.g. a scene.blend1)
    starts = [e["unit"] for e in events(out) if e["event"] == "start" and e["unit"].startswith("render")]
    assert len(starts) >= killed + 1 and all(name.startswith("render long ") for name in starts)


def test_frames_are_exported_ahead_of_the_renders_with_the_bytes_of_one_export(long_sequence, tmp_path):
    _, reference, root = long_sequence
    shutil.copytree(root / "renders", tmp_path / "renders")
    blendgen("export", tmp_path)  # one export of the whole sequence, after its renders
    assert compared_files(tmp_path) == reference
    order = [(e["unit"], e["event"]) for e in events(root)]
    ahead = [unit for unit, event in order if re.fullmatch(r"export long \d+-\d+", unit) and event == "end"]
    assert ahead and order.index((ahead[0], "start")) < order.index(("render long 1-24", "end"))


@default_blender_only
def test_sigkill_during_the_export_then_resume_exports_only_the_frames_left_and_the_same_bytes(long_sequence,
                                                                                               tmp_path):
    recipe, reference, root = long_sequence
    out = tmp_path / "out"
    shutil.copytree(root / "renders", out / "renders")  # rendered, and recorded so, but nothing exported:
    rendered = [line for line in (root / "manifest.jsonl").read_text().splitlines() if '"kind": "frame"' in line]
    (out / "manifest.jsonl").write_text("".join(line + "\n" for line in rendered))  # one export of 24 frames
    argv = [sys.executable, "-m", "blendgen", "render", str(recipe), "-o", str(out), "--workers", "1"]
    process = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    exported = []
    for line in process.stderr:
        exported += [int(f) for f in EXPORTED.findall(line)]
        if len(exported) >= 10:
            process.kill()  # SIGKILL, with 10 frames exported and recorded (they are shown once recorded)
            break
    assert process.wait() == -signal.SIGKILL
    wait_for(lambda: not workers_running(), timeout=30)
    lines = [json.loads(line) for line in (out / "manifest.jsonl").read_text().splitlines()]
    kept = {name: (out / name).stat().st_ino for e in lines if e["kind"] == "export" for name in e["files"]}
    result = subprocess.run(argv, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert {name: (out / name).stat().st_ino for name in kept} == kept  # not written again
    again = [int(f) for f in EXPORTED.findall(result.stderr)]
    # the frames left, but those the killed export wrote and had no time to show (recorded, or found whole)
    assert again == sorted(again) and again[-1] == 24 and not set(again) & set(exported)
    assert not REPORTED.findall(result.stderr)  # every frame was rendered
    assert compared_files(out) == reference  # the sequence's own files too (labels, MOT, flow colours)
    lines = [json.loads(line) for line in (out / "manifest.jsonl").read_text().splitlines()]
    assert sorted(e["frame"] for e in lines if e["kind"] == "export" and "frame" in e) == list(range(1, 25))


@default_blender_only
def test_one_sequence_on_three_workers_is_cut_in_three_and_gives_the_bytes_of_one(long_sequence, tmp_path):
    recipe, reference, _ = long_sequence
    blendgen("render", recipe, "-o", tmp_path / "three", "--workers", 3)
    assert compared_files(tmp_path / "three") == reference
    starts = {e["unit"] for e in events(tmp_path / "three") if e["event"] == "start"}
    renders = {unit for unit in starts if unit.startswith("render")}
    assert renders == {"render long 1-8", "render long 9-16", "render long 17-24"} and "export long" in starts
    assert all(re.fullmatch(r"export long \d+-\d+", unit) for unit in starts - renders - {"export long"})  # ahead


def test_a_spare_export_worker_waits_for_its_spec_and_ends_quietly_when_none_comes():
    spare = worker.start(None)  # the pool's while renders run: it imports the exporters meanwhile
    time.sleep(0.5)
    assert spare.poll() is None  # waiting on its stdin
    spare.stdin.close()  # the run needed no more exports
    assert spare.wait(timeout=60) == 0 and spare.stdout.read() == ""


def test_render_units_cover_the_missing_frames_in_stretches_cut_for_the_workers():
    assert stretches([1, 2, 3, 7, 9, 10]) == [(1, 3), (7, 7), (9, 10)]
    assert render_units({"a": [1, 2, 3, 4, 5, 6], "b": [1, 2]}, None, 2) == \
        [Unit("render", "a", 1, 6), Unit("render", "b", 1, 2)]  # as many stretches as workers: kept whole
    assert render_units({"a": list(range(1, 25))}, None, 3) == \
        [Unit("render", "a", 1, 8), Unit("render", "a", 9, 16), Unit("render", "a", 17, 24)]
    assert render_units({"a": [3, 4, 5, 6, 20]}, None, 3) == \
        [Unit("render", "a", 3, 4), Unit("render", "a", 5, 6), Unit("render", "a", 20, 20)]
    assert render_units({"a": [1, 2, 3, 4, 5]}, 2, 8) == \
        [Unit("render", "a", 1, 2), Unit("render", "a", 3, 4), Unit("render", "a", 5, 5)]  # --chunk wins


def test_exports_ahead_take_frames_whose_neighbours_are_rendered_in_stretches_worth_a_process():
    rendered = set(range(1, 11))
    assert export_ahead(24, rendered, set(), 1) == (1, 9)  # frame 10 waits for 11
    assert export_ahead(24, set(range(1, 9)), set(), 1) is None  # 7 frames: fewer than AHEAD
    assert export_ahead(24, set(range(1, 25)), set(), 1) == (1, 23)  # the last is the sequence's export's
    assert export_ahead(24, set(range(1, 21)), set(range(1, 10)), 10) == (10, 19)
    assert export_ahead(24, set(range(5, 21)), set(), 5) is None  # frame 4 is not rendered
    assert export_ahead(200, set(range(1, 21)), set(), 1) is None  # 19 frames: less than a tenth
    assert export_ahead(200, set(range(1, 31)), set(), 1) == (1, 29)


HOOK = """# makes the flight dynamics overflow inside blendgen's own code, as fps: 1e-300 once did
import blendgen.blender.attitude as attitude

derivatives = attitude.derivatives
attitude.derivatives = lambda positions, fps: derivatives(positions, 1e-300)
"""


@default_blender_only
def test_an_error_in_blendgens_own_code_is_one_line_with_its_key_not_retried_and_leaves_only_its_log(tmp_path):
    (tmp_path / "hook").mkdir()
    (tmp_path / "hook" / "sitecustomize.py").write_text(HOOK)
    drones = [{**LONG["drones"][0], "attitude": "dynamic"}]
    recipe = write_recipe(tmp_path, tiny_recipe(name="bug", frames=3, resolution=[32, 24], drones=drones))
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path / "hook"), os.environ.get("PYTHONPATH", "")])}
    result = subprocess.run([sys.executable, "-m", "blendgen", "render", str(recipe), "-o", str(out)], env=env,
                            capture_output=True, text=True)
    assert result.returncode == 1
    log = out / "logs" / "render_bug_0001-0003.log"
    line, = result.stderr.splitlines()
    assert re.fullmatch(r"blendgen: error: render bug 1-3: drones\[0\]: OverflowError: \(34, 'Numerical result out "
                        r"of range'\) \(blendgen/blender/attitude\.py:\d+: validation let this recipe through, a bug "
                        rf"to report; traceback in {re.escape(str(log))}\)", line), line
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*")) == ["logs", f"logs/{log.name}"]
    assert log.read_text().count("Traceback") == 1  # not retried
