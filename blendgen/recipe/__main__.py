"""`python -m blendgen.recipe RECIPE...`: validate recipes, print the resolved JSON of each."""

import json
import sys

from . import RecipeError, load_recipe


def main(argv=None) -> int:
    paths = sys.argv[1:] if argv is None else argv
    if not paths:
        print("usage: python -m blendgen.recipe RECIPE.yaml [...]", file=sys.stderr)
        return 2
    status = 0
    for path in paths:
        try:
            print(json.dumps(load_recipe(path), indent=2))
        except RecipeError as e:
            print(e, file=sys.stderr)
            status = 1
    return status


if __name__ == "__main__":
    raise SystemExit(main())
