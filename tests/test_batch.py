"""Batches: a recipe with ranges and choices expanded into N sequences, reproducible for a seed."""

import json
import re

import pytest
import yaml
from conftest import REPO, blendgen

from blendgen.batch import expand
from blendgen.recipe import RecipeError, load_recipe

BATCH = {
    "name": "mix", "fps": 10, "frames": 3, "resolution": [48, 36], "render": {"samples": 1},
    "scene": {"choice": [{"kind": "field", "sun_elevation": {"range": [10, 60]}}, {"kind": "empty"}]},
    "camera": {"fov": {"range": [50, 70]}, "position": [0, 0, {"range": [1, 2]}], "rotation": [90, 0, 0]},
    "drones": [{
        "name": "a", "model": {"choice": ["micro_quad", "large_quad"]}, "rpm": {"range": [4000, 9000]},
        "flight": {"choice": [
            {"encounter": {"kind": "head_on", "distance": {"range": [3, 5]}, "closing_speed": {"range": [1.1, 2.3]}}},
            {"csv": "flight.csv"},  # relative to the batch recipe: absolute in the written recipes
        ]},
    }],
}


def write_batch(folder, data=BATCH):
    (folder / "flight.csv").write_text("time,x,y,z\n0,0,3,1.5\n1,1,3,1.5\n")
    path = folder / "mix.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def test_expansion_is_reproducible_and_seeded(tmp_path):
    path = write_batch(tmp_path)
    four = expand(path, 4, seed=1)
    assert expand(path, 4, seed=1) == four
    assert expand(path, 2, seed=1) == four[:2]  # sequence k does not depend on the count
    assert expand(path, 4, seed=2) != four
    assert [r["name"] for r in four] == ["mix_000", "mix_001", "mix_002", "mix_003"]
    assert len({r["seed"] for r in four}) == 4
    for r in expand(path, 12, seed=1):
        assert 50 <= r["camera"]["fov"] <= 70 and isinstance(r["drones"][0]["rpm"], int)
        assert r["scene"]["kind"] in ("field", "empty")
        assert r["drones"][0]["flight"].get("csv", str(tmp_path / "flight.csv")) == str(tmp_path / "flight.csv")


@pytest.mark.parametrize("value, expected", [
    ({"range": [70, 50]}, r"mix\.yaml:\d+: camera\.fov\.range: expected \[lo, hi\], two numbers with lo <= hi, "
                          r"got \[70, 50\]"),
    ({"choice": []}, r"mix\.yaml:\d+: camera\.fov\.choice: expected a non-empty list to choose from, got \[\]"),
])
def test_bad_draws_are_one_line_errors(tmp_path, value, expected):
    path = write_batch(tmp_path, {**BATCH, "camera": {**BATCH["camera"], "fov": value}})
    with pytest.raises(RecipeError) as info:
        expand(path, 2, seed=0)
    assert re.fullmatch(r".*" + expected, str(info.value)), str(info.value)


def test_every_sequence_is_validated_before_anything_is_written(tmp_path):
    path = write_batch(tmp_path, {**BATCH, "camera": {**BATCH["camera"], "fov": {"range": [170, 200]}}})
    result = blendgen("batch", path, "--count", "6", "-o", tmp_path / "out", check=False)
    assert result.returncode == 2
    bad = [r["name"] for r in expand(path, 6, seed=0) if r["camera"]["fov"] > 179]
    assert 0 < len(bad) < 6
    lines = result.stderr.strip().splitlines()  # one per invalid sequence, naming it
    assert [re.fullmatch(r"blendgen: error: .*mix\.yaml:\d+: camera\.fov: expected a number in \[1, 179\], got "
                         r"[\d.]+ \(sequence (mix_\d+) of seed 0\)", line)[1] for line in lines] == bad, lines
    assert not (tmp_path / "out").exists()


def dataset_files(root):
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*"))
            if p.is_file() and (p.parent.name == "recipes" or p.parent.name == "objects")}


@pytest.mark.render
def test_same_seed_gives_identical_recipes_and_labels(tmp_path):
    path = write_batch(tmp_path)
    for out in ("a", "b"):
        blendgen("batch", path, "--count", "2", "--seed", "5", "-o", tmp_path / out)
    a, b = dataset_files(tmp_path / "a"), dataset_files(tmp_path / "b")
    assert sorted(a) == ["recipes/mix_000.yaml", "recipes/mix_001.yaml",
                         "training/objects/mix_000.json", "training/objects/mix_001.json"]
    assert a == b
    for name in ("mix_000", "mix_001"):
        meta = [json.loads((tmp_path / out / "renders" / name / "metadata.json").read_text()) for out in "ab"]
        assert meta[0] == meta[1]
        assert meta[0]["recipe"] == load_recipe(tmp_path / "a" / "recipes" / f"{name}.yaml")
    blendgen("batch", path, "--count", "2", "--seed", "6", "-o", tmp_path / "c", "--no-export")
    assert dataset_files(tmp_path / "c") != {k: v for k, v in a.items() if k.startswith("recipes/")}


def is_batch_recipe(path):
    return re.search(r"\b(range|choice):", path.read_text()) is not None


def test_batch_recipe_draws_validate(tmp_path):
    # plain example recipes validate and render in tests/test_scenes.py
    recipes = sorted((REPO / "recipes").glob("*.yaml"))
    batches = [p for p in recipes if is_batch_recipe(p)]
    assert REPO / "recipes" / "batch.yaml" in batches
    for path in batches:
        for k, recipe in enumerate(expand(path, 6, seed=0)):
            concrete = tmp_path / f"{path.stem}_{k}.yaml"
            concrete.write_text(yaml.safe_dump(recipe))
            load_recipe(concrete)
