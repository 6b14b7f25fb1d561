"""Recipes: load a YAML recipe, validate it fully and resolve it, before Blender starts.

Needs only the standard library and PyYAML (no bpy, no numpy), so it runs inside an official
Blender's bundled Python too once ``blendgen setup-blender`` installed PyYAML there.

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

__all__ = ["RecipeError", "load_recipe", "resolve_recipe"]


def load_recipe(path, overrides: dict | None = None) -> dict:
    """Load, validate and resolve the recipe at ``path``.

    ``overrides`` (e.g. from the command line) may set ``frames``, ``resolution`` ([W, H]) and
    ``samples`` (render.samples); a None value means "not overridden". They are validated with the
    same rules as the recipe keys and replace them before the recipe is resolved (so ``resolution``
    also beats a camera preset's resolution, and per-frame flight profiles get the overridden frame count).
    """
    file = os.fspath(path)
    data, lines = load_yaml(file)
    return resolve_recipe(data, file, lines, overrides)


def resolve_recipe(data, file, lines: dict, overrides: dict | None = None, note: str | None = None) -> dict:
    """Validate and resolve recipe ``data`` read from ``file`` (``lines``: key path -> line, for errors;
    relative paths are relative to the file's folder) with ``overrides`` as in load_recipe; ``note`` is
    added to every error (e.g. which sequence of a batch it is)."""
    file = os.fspath(file)
    if overrides:
        given = {k: (list(v) if isinstance(v, tuple) else v) for k, v in dict(overrides).items()
                 if v is not None}
        check(schema.OVERRIDES, given, ("overrides",), Context(file, {}, os.getcwd()))
        if isinstance(data, dict):
            data = dict(data)  # the caller's stays as given: only top-level keys change, render is new
            for key, value in given.items():
                render = data.get("render")
                if key != "samples":
                    data[key] = value
                elif render is None or isinstance(render, dict):  # else validation names render
                    data["render"] = {**(render or {}), "samples": value}
    ctx = Context(file, lines, os.path.dirname(os.path.abspath(file)), load_yaml, note)
    return check(schema.RECIPE, data, (), ctx)
