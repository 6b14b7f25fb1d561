"""``blendgen batch``: expand a recipe whose values may be ranges or choices into N concrete sequences.

Anywhere in a batch recipe a value may be ``{range: [lo, hi]}`` (uniform; integers when both bounds
are integers) or ``{choice: [a, b, ...]}`` (one of the items, itself expanded). Sequence k gets its own
generator, drawn from ``random.Random(seed)``, so a batch is reproducible for a seed and the first k
sequences do not depend on the count. All are validated before anything is written (``blendgen validate``
does the same); the concrete recipes are then written to ``DIR/recipes/`` (paths made absolute, so they
render from there) and rendered into ``DIR``.
"""

from __future__ import annotations

import os
import random
import re
from pathlib import Path

import yaml

from blendgen.atomic import atomic_write
from blendgen.errors import UserError
from blendgen.recipe import resolve_recipe, schema
from blendgen.recipe.errors import RecipeError, short_repr
from blendgen.recipe.validate import File, FileOr, List, Map, Variants, Vec
from blendgen.recipe.yamlio import load_yaml

DRAWS = ("range", "choice")
BATCH_NAME = r"[A-Za-z0-9_-]{1,56}"  # + "_<k:03d>" (up to 6 digits): a sequence name (schema.NAME)
MAX_COUNT = 100_000


def _number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _is_draw(value) -> bool:
    """Whether a value is a draw: ``{range: ...}`` or ``{choice: ...}``."""
    return isinstance(value, dict) and len(value) == 1 and next(iter(value)) in DRAWS


def is_batch(data) -> bool:
    """Whether recipe data holds a range or a choice anywhere: a batch recipe, not a sequence's."""
    if isinstance(data, dict):
        return _is_draw(data) or any(map(is_batch, data.values()))
    return isinstance(data, list) and any(map(is_batch, data))


def _draw(value, rng, path, fail, lines, drawn_lines, at=()):
    """``value`` with every range and choice replaced by a draw from ``rng``. ``path`` is where ``value``
    is in the batch recipe, ``at`` where the draw goes in the concrete one; ``drawn_lines`` gets the batch
    recipe's line (from ``lines``) of every concrete key path, for errors."""
    if path in lines:
        drawn_lines[at] = lines[path]
    if _is_draw(value):
        (kind, arg), = value.items()
        if kind == "range":
            if not (isinstance(arg, list) and len(arg) == 2 and all(map(_number, arg)) and arg[0] <= arg[1]):
                raise fail(path + ("range",), f"expected [lo, hi], two numbers with lo <= hi, got {arg!r}")
            lo, hi = arg
            return rng.randint(lo, hi) if isinstance(lo, int) and isinstance(hi, int) else round(rng.uniform(lo, hi), 6)
        if not (isinstance(arg, list) and arg):
            raise fail(path + ("choice",), f"expected a non-empty list to choose from, got {arg!r}")
        index = rng.randrange(len(arg))
        return _draw(arg[index], rng, path + ("choice", index), fail, lines, drawn_lines, at)
    if isinstance(value, dict):
        return {k: _draw(v, rng, path + (k,), fail, lines, drawn_lines, at + (k,)) for k, v in value.items()}
    if isinstance(value, list):
        return [_draw(v, rng, path + (i,), fail, lines, drawn_lines, at + (i,)) for i, v in enumerate(value)]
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


def _expansions(batch_file, count: int, seed: int) -> list[tuple[dict, dict]]:
    """The ``count`` concrete recipes of the batch recipe ``batch_file``, each with its line map (concrete key
    path -> line in ``batch_file``)."""
    data, lines = load_yaml(batch_file)

    def fail(path, message):
        known = next((lines[path[:n]] for n in range(len(path), -1, -1) if path[:n] in lines), None)
        return RecipeError(message, file=batch_file, line=known, keypath=path)

    name = data.get("name") if isinstance(data, dict) else data
    if not isinstance(name, str) or not re.fullmatch(BATCH_NAME, name):
        raise fail(("name",), f"expected a batch recipe: a mapping with a name: matching {BATCH_NAME} "
                   f"(sequences are named <name>_000, <name>_001, ...), got {short_repr(name)}")
    master, base = random.Random(seed), os.path.dirname(os.path.abspath(batch_file))
    expansions = []
    for k in range(count):
        rng = random.Random(master.randrange(2**63))  # one draw per sequence: prefixes do not depend on count
        drawn_lines = {}
        recipe = _absolute_paths(schema.RECIPE, _draw(data, rng, (), fail, lines, drawn_lines), base)
        recipe.update(name=f"{data['name']}_{k:03d}", seed=rng.randrange(2**31))
        expansions.append((recipe, drawn_lines))
    return expansions


def expand(batch_file, count: int, seed: int) -> list[dict]:
    """The ``count`` concrete recipes (plain data) of the batch recipe ``batch_file``."""
    return [recipe for recipe, _ in _expansions(batch_file, count, seed)]


def resolve_batch(batch_file, count: int, seed: int, overrides=None) -> list[tuple[dict, dict]]:
    """Every sequence of the batch as (concrete recipe, resolved recipe with ``overrides``), all validated:
    otherwise a UserError with one line per invalid sequence, naming it."""
    if not 1 <= count <= MAX_COUNT:
        raise RecipeError(f"expected a count in [1, {MAX_COUNT}], got {count}", file=batch_file)
    resolved, problems = [], []
    for recipe, lines in _expansions(batch_file, count, seed):
        try:
            resolved.append((recipe, resolve_recipe(recipe, batch_file, lines, overrides,
                                                    note=f"sequence {recipe['name']} of seed {seed}")))
        except RecipeError as error:
            problems.append(str(error))
    if problems:
        raise UserError("\n".join(problems))
    return resolved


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
    """Expand and validate every sequence, write their recipes, then render (and export) them all into
    ``out_root`` (blendgen.orchestrate.run with ``options``); returns the exit status."""
    sequences = resolve_batch(batch_file, count, seed, overrides)
    from blendgen.orchestrate.runner import output_root, run

    write_recipes([recipe for recipe, _ in sequences], output_root(out_root))
    print(f"blendgen: batch of {count} sequences (seed {seed}): recipes in {Path(out_root) / 'recipes'}")
    return run([resolved for _, resolved in sequences], out_root, options)
