"""The built world of a landscape: its keys fail in one line; a wind turbine's rotor turns as a moving part
of the world, whose flow and occlusion follow its own motion exactly and which no label counts as static
world or as a drone. (The built-in scenes with buildings, lines and turbines are checked with the other
landscapes in tests/test_worlds.py.)"""

import cv2
import numpy as np
import pytest

from analytic import predicted_depth, predicted_flow
from blendgen.batch import resolve_batch
from blendgen.export.occlusion import flow_occlusions
from blendgen.export.samples import read_samples
from blendgen.export.source import RenderedSequence
from blendgen.exr import read_passes
from blendgen.formats.masks import read_mask16, read_mask8
from blendgen.recipe import RecipeError, load_recipe
from conftest import REPO, blendgen, tiny_recipe, write_recipe

BUILT = ["suburb", "harbour", "city_roofs"]


def landscape(**keys):
    return {"kind": "landscape", **keys}


@pytest.mark.parametrize("scene, message", [
    (landscape(buildings=[{"layout": "village"}]), r"scene\.buildings\[0\]\.layout: expected one of 'town', 'suburb', "
     r"'harbour'"),
    (landscape(buildings=[{"height": [9, 5]}]), r"scene\.buildings\[0\]\.height: expected \[min, max\] with min "
     r"<= max"),
    (landscape(buildings=[{"roof": "domed"}]), r"scene\.buildings\[0\]\.roof: expected one of 'flat', 'pitched', "
     r"'mixed'"),
    (landscape(buildings=[{"colors": [[1, 2, 0]]}]), r"scene\.buildings\[0\]\.colors\[0\]\[1\]: expected a number in "
     r"\[0, 1\], got 2"),
    (landscape(lines=[{"kind": "tramline"}]), r"scene\.lines\[0\]\.kind: expected one of 'power_line', 'pylons', "
     r"'fence', 'lamps'"),
    (landscape(lines=[{"kind": "pylons", "points": [[0, 0], [0, 0]]}]), r"scene\.lines\[0\]\.points\[1\]: expected a "
     r"point different from the previous one"),
    (landscape(lines=[{"kind": "fence", "points": [[0, 0]]}]), r"scene\.lines\[0\]\.points: expected a list of 2 to "
     r"256 \[x, y\] points"),
    (landscape(wind_turbines=[{"rotor_diameter": 200, "hub_height": [80, 90]}]),
     r"scene\.wind_turbines\[0\]\.rotor_diameter: expected a diameter whose blades clear the ground by 5 m"),
    (landscape(wind_turbines=[{"rpm": 100}]), r"scene\.wind_turbines\[0\]\.rpm: expected a number in \[0, 60\], "
     r"got 100"),
    ({"kind": "urban", "buildings": []}, r"unknown key 'buildings' for kind 'urban' \(it belongs to kind "
     r"'landscape'\)"),
])
def test_built_world_key_errors(tmp_path, scene, message):
    with pytest.raises(RecipeError, match=message) as error:
        load_recipe(write_recipe(tmp_path, tiny_recipe(scene=scene)))
    assert "\n" not in str(error.value)


def test_the_built_in_built_scenes_validate_and_a_line_takes_its_kinds_defaults(tmp_path):
    for name in BUILT:
        scene = load_recipe(write_recipe(tmp_path, tiny_recipe(scene=str(REPO / "scenes" / f"{name}.yaml"))))["scene"]
        assert scene["kind"] == "landscape" and scene["buildings"]
    line = load_recipe(write_recipe(tmp_path, tiny_recipe(scene=landscape(
        lines=[{"kind": "pylons", "points": [[0, 0], [500, 0]]}]))))["scene"]["lines"][0]
    assert (line["spacing"], line["height"]) == (250.0, 32.0)


def test_a_batch_draws_the_built_world(tmp_path):
    scene = landscape(buildings=[{"layout": {"choice": ["town", "suburb", "harbour"]}, "count": {"range": [5, 50]},
                                  "height": [{"range": [3, 6]}, {"range": [9, 30]}]}],
                      lines=[{"kind": {"choice": ["power_line", "pylons", "fence", "lamps"]}}],
                      wind_turbines=[{"rpm": {"range": [8.0, 20.0]}}])
    batch = write_recipe(tmp_path, tiny_recipe(name="drawn", scene=scene))
    scenes = [resolved["scene"] for _, resolved in resolve_batch(batch, 12, 5)]
    assert {s["buildings"][0]["layout"] for s in scenes} == {"town", "suburb", "harbour"}
    assert len({s["buildings"][0]["count"] for s in scenes}) > 6 and len({s["lines"][0]["kind"] for s in scenes}) > 2
    assert all(8 <= s["wind_turbines"][0]["rpm"] <= 20 for s in scenes)


@pytest.mark.render
def test_a_wind_turbines_rotor_moves_with_exact_flow_and_occlusion_and_is_neither_static_nor_a_drone(tmp_path):
    scene = landscape(relief=0, terrain_size=2000, ground="meadow",
                      wind_turbines=[{"count": 1, "distance": 60, "length": 0, "hub_height": [30, 30],
                                      "rotor_diameter": 40, "rpm": 60}])
    recipe = tiny_recipe(name="turbine", scene=scene, resolution=[64, 48], frames=2, fps=25,
                         camera={"fov": 60, "baseline": None, "look_at": [0, 60, 28],
                                 "flight": {"points": [[-2, -5, 8], [2, -5, 9]], "smooth": False}},
                         drones=[{"name": "quad", "model": "micro_quad",
                                  "flight": {"points": [[0, 8, 4], [1, 8, 4.2]], "smooth": False}}])
    out = tmp_path / "out"
    blendgen("render", write_recipe(tmp_path, recipe), "-o", out, "--frames", "2", "--samples", "2")
    seq = RenderedSequence.load(out / "renders" / "turbine")
    (rotor,) = [o for o in seq.metadata["objects"] if o["drone"] == 0]
    poses = [np.array(f["world"][rotor["part"]]) for f in seq.metadata["frames"]]
    turned = np.degrees(np.arccos(np.clip((np.trace(poses[1][:3, :3] @ poses[0][:3, :3].T) - 1) / 2, -1, 1)))
    assert turned == pytest.approx(360 * 60 / 60 / 25, abs=0.01)  # rpm / 60 / fps turns per frame
    here, _ = read_samples(seq, "left", 0, with_flow=False)
    there, _ = read_samples(seq, "left", 1, with_flow=False)
    moving, static = here.objects == rotor["index"], here.objects == 0
    assert moving.sum() > 25 and static.sum() > 600
    exported = cv2.readOpticalFlow(str(out / "training" / "flow" / "turbine" / "frame_0001.flo"))
    truth = predicted_flow(seq, here.depth, here.objects, 0, 1)
    as_if_static = predicted_flow(seq, here.depth, np.zeros_like(here.objects), 0, 1)
    error = np.linalg.norm(exported - truth, axis=-1)
    assert np.percentile(error[moving], 99) <= 0.05 and np.percentile(error[static], 99) <= 0.05
    assert np.median(np.linalg.norm(as_if_static - truth, axis=-1)[moving]) > 1  # it really turns
    unmatched = read_mask8(out / "training" / "occlusions" / "turbine" / "frame_0001.png")
    hidden, leaving = flow_occlusions(truth.astype(np.float32), predicted_depth(seq, here.depth, here.objects, 0, 1)
                                      .astype(np.float32), there.depth)
    world = moving | static
    assert np.mean(unmatched[world] != (hidden | leaving)[world]) < 0.005
    rigid = read_mask8(out / "training" / "rigid" / "turbine" / "frame_0001.png")
    assert not rigid[moving].any() and rigid[static].all()  # the rotor is no static world
    assert not read_mask16(out / "training" / "instance_masks" / "turbine" / "frame_0001.png")[moving].any()  # no drone


@pytest.mark.render
def test_the_built_world_is_seeded(tmp_path):
    town = {"layout": "town", "count": 12, "distance": 25, "length": 80, "depth": 40, "height": [6, 15]}
    lines = [{"kind": "pylons", "points": [[-200, 90], [200, 90]]}, {"kind": "fence", "points": [[-8, 12], [8, 12]]},
             {"kind": "lamps", "points": [[-20, 15], [20, 15]]}]
    turbines = {"count": 2, "distance": 300, "length": 200, "rotor_diameter": 60, "hub_height": [60, 70]}
    scene = landscape(relief=0, terrain_size=1000, buildings=[town], lines=lines, wind_turbines=[turbines])
    camera = {"fov": 70, "baseline": None, "position": [0, -5, 3], "look_at": [0, 40, 8]}

    def shot(folder):
        (tmp_path / folder).mkdir()
        path = write_recipe(tmp_path / folder, tiny_recipe(name="built", seed=3, scene=scene, resolution=[48, 32],
                                                           camera=camera))
        blendgen("render", path, "-o", tmp_path / folder / "out", "--frames", "2", "--samples", "1", "--no-export")
        frames = tmp_path / folder / "out" / "renders" / "built" / "left"
        return [(frames / f"frame_000{k}.{suffix}").read_bytes() for k in (1, 2) for suffix in ("exr", "png")], \
            read_passes(frames / "frame_0001.exr").depth

    (first, depth), (again, _) = shot("first"), shot("again")
    assert np.isfinite(depth).mean() > 0.5 and first == again  # same recipe and seed, same bytes
