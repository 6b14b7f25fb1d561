"""Render a recipe inside an official Blender install:

    blender -b -P <repo>/blendgen/blender/entry.py -- RECIPE -o DIR [--frames N] [--resolution WxH] [--samples N]

Blender's bundled Python has the standard library, numpy and bpy; recipes need PyYAML too, which
``blendgen setup-blender BLENDER`` installs there once. Exporting (OpenCV, OpenEXR) is left to
``blendgen export DIR`` outside Blender.
"""

import argparse
import shlex
import sys
from pathlib import Path

try:
    import yaml  # noqa: F401  (recipes are read with PyYAML)
except ImportError:
    print(f"blendgen: error: this Blender's Python ({sys.executable}) has no PyYAML: install it once with "
          f"`blendgen setup-blender {shlex.quote(sys.argv[0])}`", file=sys.stderr)
    sys.exit(2)

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from blendgen.cli import add_recipe_arguments, render_overrides  # noqa: E402
from blendgen.errors import UserError, report_warnings  # noqa: E402


def main(argv):
    parser = argparse.ArgumentParser(prog="blender -b -P blendgen/blender/entry.py --")
    parser.add_argument("recipe", type=Path, help="YAML recipe of one sequence")
    add_recipe_arguments(parser)
    args = parser.parse_args(argv)
    report_warnings(lambda line: print(line, file=sys.stderr))
    from blendgen.blender.run import render_sequence
    from blendgen.recipe import load_recipe

    try:
        recipe = load_recipe(args.recipe, render_overrides(args))
        render_sequence(recipe, args.output)
    except UserError as error:
        print(f"blendgen: error: {error}", file=sys.stderr)
        return 2
    print(f"blendgen: rendered; export the ground truth with: blendgen export {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []))
