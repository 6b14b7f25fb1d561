"""Recipes: load a YAML recipe, validate it fully and resolve it, before Blender starts.

Works without bpy and without PyYAML (then :mod:`blendgen.recipe.miniyaml` reads the files), so
it runs inside an official Blender's bundled Python too. Only the standard library is used.

    recipe = load_recipe("recipes/demo.yaml", overrides={"frames": 4})

returns the resolved recipe (plain JSON-serialisable data, every key present, defaults filled,
paths absolute, trajectory files inlined). Any problem raises :class:`RecipeError`, whose
``str()`` is one line ``<file>:<line>: <key.path>: <what was expected>, got <value>``.
"""

from __future__ import annotations

import os

from . import schema
from .errors import RecipeError
from .validate import Context, check
from .yamlio import load_yaml

__all__ = ["RecipeError", "load_recipe"]


def load_recipe(path, overrides: dict | None = None) -> dict:
    """Load, validate and resolve the recipe at ``path``.

    ``overrides`` (e.g. from the command line) may set ``frames``, ``resolution`` ([W, H]) and
    ``samples`` (render.samples); a None value means "not overridden". They are validated with the
    same rules as the recipe keys and applied after the recipe is resolved (so ``resolution``
    also beats a camera preset's resolution).
    """
    file = os.fspath(path)
    data, lines = load_yaml(file)
    ctx = Context(file, lines, os.path.dirname(os.path.abspath(file)), load_yaml)
    recipe = check(schema.RECIPE, data, (), ctx)
    if overrides:
        given = {k: (list(v) if isinstance(v, tuple) else v) for k, v in dict(overrides).items()
                 if v is not None}
        octx = Context(file, {}, os.getcwd())
        applied = check(schema.OVERRIDES, given, ("overrides",), octx)
        for key in given:
            if key == "samples":
                recipe["render"]["samples"] = applied[key]
            else:
                recipe[key] = applied[key]
    return recipe
