"""``blendgen`` command line: validate, render, batch, export, stats, drone import, setup-blender."""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path


def _resolution(text):
    try:
        width, height = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WxH, e.g. 320x240, got {text!r}") from None
    return [width, height]


def render_overrides(args) -> dict:
    """The quick-preview overrides given on a render command line."""
    names = {"frames": args.frames, "resolution": args.resolution, "samples": args.samples}
    return {key: value for key, value in names.items() if value is not None}


def add_recipe_arguments(parser):
    """-o and the quick-preview overrides (also taken by blendgen/blender/entry.py)."""
    parser.add_argument("-o", "--output", type=Path, required=True, help="dataset root to render into")
    parser.add_argument("--frames", type=int, help="override the recipe's frame count")
    parser.add_argument("--resolution", type=_resolution, help="override the resolution, WxH")
    parser.add_argument("--samples", type=int, help="override the Cycles samples")


def _add_run_arguments(parser):
    add_recipe_arguments(parser)
    parser.add_argument("--no-export", action="store_true", help="only render the raw passes")
    parser.add_argument("--workers", type=_positive, help="render processes at a time on this machine "
                        "(default: one per GPU for GPU recipes, else 1)")
    parser.add_argument("--cluster", metavar="ADDRESS", help="run on Ray: 'ray' (a local Ray), 'auto' (the "
                        "cluster this machine belongs to), ray://HOST:PORT or a cluster address")
    parser.add_argument("--cpus-per-unit", type=_positive, default=1, help="with --cluster: CPUs (Cycles "
                        "threads) each render asks for (default 1)")
    parser.add_argument("--chunk", type=_positive, help="frames per render unit (default: whole sequences)")
    parser.add_argument("--retries", type=int, default=2, help="attempts after a unit crashes (default 2)")
    parser.add_argument("--overwrite", action="store_true",
                        help="render sequences again that the output root holds from another recipe")
    parser.add_argument("--verbose", action="store_true", help="show Blender's output (default: logs/)")


def _positive(text):
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}")
    return value


def _run_options(args):
    from blendgen.orchestrate.runner import Options

    return Options(workers=args.workers, cluster=args.cluster, chunk=args.chunk, retries=args.retries,
                   overwrite=args.overwrite, export=not args.no_export, verbose=args.verbose,
                   cpus_per_unit=args.cpus_per_unit)


def _validate(args):
    from blendgen.recipe import load_recipe

    recipe = load_recipe(args.recipe)
    print(f"{args.recipe}: ok ({recipe['frames']} frames, {len(recipe['drones'])} drones)")
    return 0


def _render(args):
    from blendgen.orchestrate.runner import run
    from blendgen.recipe import load_recipe
    from blendgen.recipe.errors import RecipeError

    recipes = [load_recipe(path, render_overrides(args)) for path in args.recipe]
    names = [recipe["name"] for recipe in recipes]
    for path, name in zip(args.recipe, names):
        if names.count(name) > 1:
            raise RecipeError(f"expected a name no other recipe of the command has, got {name!r}", file=path,
                              keypath=("name",))
    return run(recipes, args.output, _run_options(args))


def _batch(args):
    from blendgen.batch import run_batch

    return run_batch(args.recipe, args.count, args.seed, args.output, render_overrides(args), _run_options(args))


def _export(args):
    from blendgen.atomic import confine
    from blendgen.export import export_dataset

    with confine(args.dataset):
        export_dataset(args.dataset)
    return 0


def _stats(args):
    from blendgen.atomic import confine
    from blendgen.stats import main_stats

    with confine(args.output or args.dataset / "stats"):
        return main_stats(args.dataset, args.reference, args.output, args.pass_name, args.jobs)


def _drone_import(args):
    from blendgen.meshes import load_drone

    drone = load_drone(args.mesh, args.scale, args.up, args.propellers)
    name = args.name or re.sub(r"[^A-Za-z0-9_-]+", "_", args.mesh.stem)
    from blendgen.blender.drone_import import write_library  # imports bpy: only after the mesh loaded

    write_library(drone, name, args.output)
    size = " x ".join(f"{v:.3f}" for v in drone.size)
    props = ", ".join(f"{name}_prop_{k} ({p.name})" for k, p in enumerate(drone.propellers, start=1)) \
        or "none (nothing matches --propellers)"
    print(f"{args.output}: collection {name!r}, {size} m, propellers: {props}")
    return 0


def _setup_blender(args):
    from blendgen.blender.bundled_python import set_up

    print(set_up(args.blender, args.python))
    return 0


def build_parser():
    parser = _Parser(prog="blendgen", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)

    validate = commands.add_parser("validate", help="check a recipe without rendering")
    validate.add_argument("recipe", type=Path)
    validate.set_defaults(run=_validate)

    render = commands.add_parser("render", help="render recipes (then export the dataset)")
    render.add_argument("recipe", type=Path, nargs="+", help="YAML recipes, one sequence each")
    _add_run_arguments(render)
    render.set_defaults(run=_render)

    batch = commands.add_parser("batch", help="expand a recipe with ranges/choices into N sequences, render them")
    batch.add_argument("recipe", type=Path, help="YAML batch recipe")
    _add_run_arguments(batch)
    batch.add_argument("--count", type=int, required=True, help="number of sequences")
    batch.add_argument("--seed", type=int, default=0, help="batch seed (same seed, same sequences)")
    batch.set_defaults(run=_batch)

    export = commands.add_parser("export", help="(re-)export ground truth from rendered EXRs, without Blender")
    export.add_argument("dataset", type=Path, help="dataset root holding renders/<seq>/")
    export.set_defaults(run=_export)

    stats = commands.add_parser("stats", help="MPI-Sintel-style statistics report")
    from blendgen.stats import add_arguments as add_stats_arguments

    add_stats_arguments(stats)
    stats.set_defaults(run=_stats)

    drone = commands.add_parser("drone", help="drone model libraries").add_subparsers(dest="drone_command",
                                                                                     required=True)
    drone_import = drone.add_parser("import", help="turn a glTF/OBJ/STL file into a library .blend to link")
    drone_import.add_argument("mesh", type=Path, help="a .gltf, .glb, .obj or .stl file")
    drone_import.add_argument("-o", "--output", type=Path, required=True, help="library .blend to write")
    drone_import.add_argument("--name", help="collection name (default: the file name)")
    drone_import.add_argument("--scale", type=float, default=1.0, help="metres per file unit (default 1)")
    drone_import.add_argument("--up", choices=["y", "z"], help="the file's up axis (default y for glTF, else z)")
    drone_import.add_argument("--propellers", default="*prop*", help="glob on part names (default *prop*)")
    drone_import.set_defaults(run=_drone_import)

    setup = commands.add_parser("setup-blender", help="install PyYAML into an official Blender's Python "
                                "(for blender -b -P blendgen/blender/entry.py)")
    interpreter = setup.add_mutually_exclusive_group(required=True)
    interpreter.add_argument("blender", nargs="?", type=Path, help="the Blender binary")
    interpreter.add_argument("--python", type=Path, help="or its Python executable itself")
    setup.set_defaults(run=_setup_blender)
    return parser


class _Parser(argparse.ArgumentParser):
    """Usage errors in one line (argparse prints the usage first)."""

    def error(self, message):
        self.exit(2, f"blendgen: error: {message} (see {self.prog} --help)\n")


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    from blendgen.errors import UserError

    try:
        return args.run(args)
    except UserError as error:
        print(f"blendgen: error: {error}", file=sys.stderr)
        return 2
    except OSError as error:  # a write failing (full disk, read-only file system) or a file vanishing
        where = f"{error.filename}: " if error.filename else ""
        print(f"blendgen: error: {where}{error.strerror or error}", file=sys.stderr)
        return 2
