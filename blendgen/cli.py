"""``blendgen`` command line: validate, render, batch, export, stats, drone import."""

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


def add_render_arguments(parser):
    parser.add_argument("recipe", type=Path, help="YAML recipe of one sequence")
    parser.add_argument("-o", "--output", type=Path, required=True, help="dataset root to render into")
    parser.add_argument("--frames", type=int, help="override the recipe's frame count")
    parser.add_argument("--resolution", type=_resolution, help="override the resolution, WxH")
    parser.add_argument("--samples", type=int, help="override the Cycles samples")


def _validate(args):
    from blendgen.recipe import load_recipe

    recipe = load_recipe(args.recipe)
    print(f"{args.recipe}: ok ({recipe['frames']} frames, {len(recipe['drones'])} drones)")
    return 0


def _render(args):
    from blendgen.recipe import load_recipe

    recipe = load_recipe(args.recipe, render_overrides(args))
    from blendgen.blender.run import render_sequence  # imports bpy: only after the recipe is valid

    render_sequence(recipe, args.output)
    if not args.no_export:
        from blendgen.export import export_dataset

        export_dataset(args.output)
    return 0


def _batch(args):
    from blendgen.batch import run_batch

    run_batch(args.recipe, args.count, args.seed, args.output, render_overrides(args), not args.no_export)
    return 0


def _export(args):
    from blendgen.export import export_dataset

    export_dataset(args.dataset)
    return 0


def _stats(args):
    from blendgen.stats import main_stats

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


def build_parser():
    parser = argparse.ArgumentParser(prog="blendgen", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)

    validate = commands.add_parser("validate", help="check a recipe without rendering")
    validate.add_argument("recipe", type=Path)
    validate.set_defaults(run=_validate)

    render = commands.add_parser("render", help="render a recipe (then export the dataset)")
    add_render_arguments(render)
    render.add_argument("--no-export", action="store_true", help="only render the raw passes")
    render.set_defaults(run=_render)

    batch = commands.add_parser("batch", help="expand a recipe with ranges/choices into N sequences, render them")
    add_render_arguments(batch)
    batch.add_argument("--count", type=int, required=True, help="number of sequences")
    batch.add_argument("--seed", type=int, default=0, help="batch seed (same seed, same sequences)")
    batch.add_argument("--no-export", action="store_true", help="only render the raw passes")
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
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    from blendgen.errors import UserError

    try:
        return args.run(args)
    except UserError as error:
        print(f"blendgen: error: {error}", file=sys.stderr)
        return 2
