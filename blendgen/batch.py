"""``blendgen batch``: expand a recipe whose values may be ranges or choices into N concrete sequences.

Anywhere in a batch recipe a value may be ``{range: [lo, hi]}`` (uniform; integers when both bounds
are integers) or ``{choice: [a, b, ...]}`` (one of the items, itself expanded). Sequence k gets its own
generator, drawn from ``random.Random(seed)``, so a batch is reproducible for a seed and the first k
sequences do not depend on the count. The concrete recipes are written to ``DIR/recipes/`` (paths made
absolute, so they render from there), all validated before any is rendered into ``DIR``.
"""

from __future__ import annotations

import os
import random
import re
from pathlib import Path

import yaml

from blendgen.atomic import atomic_write
from blendgen.recipe import load_recipe, schema
from blendgen.recipe.errors import RecipeError, short_repr
from blendgen.recipe.validate import File, FileOr, List, Map, Variants, Vec
from blendgen.recipe.yamlio import load_yaml

DRAWS = ("range", "choice")
BATCH_NAME = r"[A-Za-z0-9_-]{1,56}"  # + "_<k:03d>" (up to 6 digits): a sequence name (schema.NAME)
MAX_COUNT = 100_000


def _number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _draw(value, rng, path, fail):
    """``value`` with every range and choice replaced by a draw from ``rng``."""
    if isinstance(value, dict) and len(value) == 1 and next(iter(value)) in DRAWS:
        (kind, arg), = value.items()
        if kind == "range":
            if not (isinstance(arg, list) and len(arg) == 2 and all(map(_number, arg)) and arg[0] <= arg[1]):
                raise fail(path + ("range",), f"expected [lo, hi], two numbers with lo <= hi, got {arg!r}")
            lo, hi = arg
            return rng.randint(lo, hi) if isinstance(lo, int) and isinstance(hi, int) else round(rng.uniform(lo, hi), 6)
        if not (isinstance(arg, list) and arg):
            raise fail(path + ("choice",), f"expected a non-empty list to choose from, got {arg!r}")
        index = rng.randrange(len(arg))
        return _draw(arg[index], rng, path + ("choice", index), fail)
    if isinstance(value, dict):
        return {k: _draw(v, rng, path + (k,), fail) for k, v in value.items()}
    if isinstance(value, list):
        return [_draw(v, rng, path + (i,), fail) for i, v in enumerate(value)]
    return value


def _absolute_paths(spec, value, base):
    """``value`` with the file paths that ``spec`` knows of made absolute (relative to ``base``)."""
    if isinstance(spec, FileOr):
        spec = spec.file if isinstance(value, str) else spec.spec
    if isinstance(spec, File) and isinstance(value, str):
        return os.path.abspath(os.path.join(base, os.path.expanduser(value)))
    if isinstance(spec, Variants) and isinstance(value, dict):
        spec = spec.variants.get(value.get(spec.key, spec.fallback))
    if isinstance(spec, Map) and isinstance(value, dict):
        return {k: _absolute_paths(spec.fields.get(k), v, base) for k, v in value.items()}
    if isinstance(spec, (List, Vec)) and isinstance(value, list):
        return [_absolute_paths(spec.item, v, base) for v in value]
    return value


def expand(batch_file, count: int, seed: int) -> list[dict]:
    """The ``count`` concrete recipes (plain data) of the batch recipe ``batch_file``."""
    data, lines = load_yaml(batch_file)

    def fail(path, message):
        known = next((lines[path[:n]] for n in range(len(path), -1, -1) if path[:n] in lines), None)
        return RecipeError(message, file=batch_file, line=known, keypath=path)

    name = data.get("name") if isinstance(data, dict) else data
    if not isinstance(name, str) or not re.fullmatch(BATCH_NAME, name):
        raise fail(("name",), f"expected a batch recipe: a mapping with a name: matching {BATCH_NAME} "
                   f"(sequences are named <name>_000, <name>_001, ...), got {short_repr(name)}")
    master, base = random.Random(seed), os.path.dirname(os.path.abspath(batch_file))
    recipes = []
    for k in range(count):
        rng = random.Random(master.randrange(2**63))  # one draw per sequence: prefixes do not depend on count
        recipe = _absolute_paths(schema.RECIPE, _draw(data, rng, (), fail), base)
        recipe.update(name=f"{data['name']}_{k:03d}", seed=rng.randrange(2**31))
        recipes.append(recipe)
    return recipes


def write_recipes(recipes: list[dict], out_root) -> list[Path]:
    folder = Path(out_root) / "recipes"
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for recipe in recipes:
        path = folder / f"{recipe['name']}.yaml"
        with atomic_write(path) as temp:
            Path(temp).write_text(yaml.safe_dump(recipe, sort_keys=False))
        paths.append(path)
    return paths


def run_batch(batch_file, count: int, seed: int, out_root, overrides=None, options=None) -> int:
    """Expand, write and validate every sequence, then render (and export) them all into ``out_root``
    (blendgen.orchestrate.run with ``options``); returns the exit status."""
    if not 1 <= count <= MAX_COUNT:
        raise RecipeError(f"expected a count in [1, {MAX_COUNT}], got {count}", file=batch_file)
    paths = write_recipes(expand(batch_file, count, seed), out_root)
    recipes = [load_recipe(path, overrides) for path in paths]
    print(f"blendgen: batch of {count} sequences (seed {seed}): recipes in {Path(out_root) / 'recipes'}")
    from blendgen.orchestrate.runner import run

    return run(recipes, out_root, options)
