"""Which products an export writes: the recipe's ``outputs`` flags (names from the recipe schema).

Flags missing from a recipe default to true (``preview`` to false); disparity products also need a stereo sequence.
Always written: the clean images (``training/clean*``) and the canonical labels
(``training/objects/<seq>.json``). ``masks`` is forced on with ``coco``, whose RLEs read them.
"""

from __future__ import annotations

from blendgen.recipe.schema import OPT_IN_OUTPUTS, OUTPUTS


def resolve_outputs(metadata: dict, overrides: dict | None = None) -> dict[str, bool]:
    """Defaults, then the recipe's ``outputs``, then ``overrides``; unknown names are an error."""
    recipe = (metadata.get("recipe") or {}).get("outputs") or {}
    flags = {name: name not in OPT_IN_OUTPUTS for name in OUTPUTS}
    for given in (recipe, overrides or {}):
        unknown = sorted(set(given) - set(OUTPUTS))
        if unknown:
            raise ValueError(f"unknown outputs {unknown}; known: {OUTPUTS}")
        flags.update({name: bool(value) for name, value in given.items()})
    flags["masks"] |= flags["coco"]
    return flags
