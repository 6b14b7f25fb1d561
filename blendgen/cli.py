"""The blendgen command line: validate, render, batch, export, stats, drone import, setup-blender."""

from __future__ import annotations

import argparse
import re
import sys
import textwrap
from pathlib import Path

DESCRIPTION = ("Synthetic drone-perception datasets rendered with Blender Cycles: one YAML recipe per "
               "sequence gives RGB (mono or stereo) with optical flow, depth, disparity, instance masks, "
               "boxes, tracks and 3D positions, exported as MPI-Sintel, KITTI, COCO, YOLO, MOTChallenge, "
               "VisDrone and Spring files.")

EXAMPLES = {
    "blendgen": """\
examples:
  blendgen validate recipes/demo.yaml             check a recipe; nothing is rendered or written
  blendgen render recipes/demo.yaml -o out/demo   render it and export the dataset into out/demo
  blendgen batch recipes/batch.yaml --count 20 --seed 1 -o out/batch
  blendgen stats out/demo                         statistics report: out/demo/stats/report.html

"blendgen COMMAND --help" shows a command's options; docs/recipe.md lists every recipe key.""",
    "validate": """\
examples:
  blendgen validate recipes/demo.yaml
  blendgen validate recipes/*.yaml
  blendgen validate my.yaml --frames 4 --resolution 160x120 --samples 4
  blendgen validate recipes/batch.yaml --count 20 --seed 1   the sequences that batch would render""",
    "render": """\
examples:
  blendgen render recipes/demo.yaml -o out/demo
  blendgen render my.yaml -o out/quick --frames 4 --resolution 160x120 --samples 4
  blendgen render recipes/head_on.yaml recipes/orbit.yaml -o out/mix --workers 2
  blendgen render my.yaml -o out/mine --cluster auto        on the Ray cluster of this machine

The same command again resumes: it does only what is missing (docs/scaling.md).""",
    "batch": """\
examples:
  blendgen batch recipes/batch.yaml --count 20 --seed 1 -o out/batch
  blendgen batch recipes/batch.yaml --count 1000 -o /shared/big --cluster auto

Every value written {range: [lo, hi]} or {choice: [a, b, ...]} is drawn anew for each sequence
(docs/recipe.md, "Batches"); the concrete recipes go to DIR/recipes/.""",
    "export": """\
examples:
  blendgen export out/demo     export again what out/demo/renders/ holds (e.g. rendered by Blender itself)""",
    "stats": """\
examples:
  blendgen stats out/demo
  blendgen stats out/mine --reference out/demo --reference /data/MPI-Sintel
  blendgen stats out/mine --reference ../shared/real_drones_dev --natural-every 1""",
    "setup-blender": """\
examples:
  blendgen setup-blender /opt/blender-5.3.1-linux-x64/blender
  blendgen setup-blender --python /opt/blender-5.3.1-linux-x64/5.3/python/bin/python3.13""",
    "drone": """\
examples:
  blendgen drone import quad.glb -o drones/quad.blend""",
    "import": """\
examples:
  blendgen drone import quad.glb -o drones/quad.blend
  blendgen drone import x8.obj -o drones/x8.blend --name x8 --scale 0.001 --propellers "rotor*"

Link the library from a recipe with library: drones/quad.blend and collection: quad.""",
}


def resolution_option(text):
    """A ``WxH`` option's value as [width, height] (its bounds are the recipe's, checked there)."""
    try:
        width, height = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WxH, e.g. 320x240, got {text!r}") from None
    return [width, height]


def render_overrides(args) -> dict:
    """The quick-preview overrides given on a command line."""
    names = {"frames": args.frames, "resolution": args.resolution, "samples": args.samples}
    return {key: value for key, value in names.items() if value is not None}


def add_override_arguments(parser):
    """The quick-preview overrides (validate, render, batch, and blendgen/blender/entry.py)."""
    parser.add_argument("--frames", type=int, metavar="N", help="override the recipe's frame count")
    parser.add_argument("--resolution", type=resolution_option, metavar="WxH", help="override the resolution")
    parser.add_argument("--samples", type=int, metavar="N", help="override the Cycles samples")


def add_recipe_arguments(parser):
    """-o and the quick-preview overrides (also taken by blendgen/blender/entry.py)."""
    parser.add_argument("-o", "--output", type=Path, required=True, metavar="DIR", help="dataset root to render into")
    add_override_arguments(parser)


def _add_run_arguments(parser):
    add_recipe_arguments(parser)
    parser.add_argument("--no-export", action="store_true", help="only render the raw passes")
    parser.add_argument("--workers", type=_positive, metavar="N", help="render processes at a time on this "
                        "machine (default: one per GPU for GPU recipes, else 1)")
    parser.add_argument("--cluster", metavar="ADDRESS", help="run on Ray: 'ray' (a local Ray), 'auto' (the "
                        "cluster this machine belongs to), ray://HOST:PORT or a cluster address")
    parser.add_argument("--cpus-per-unit", type=_positive, default=1, metavar="N", help="with --cluster: CPUs "
                        "(Cycles threads) each render asks for (default 1)")
    parser.add_argument("--chunk", type=_positive, metavar="N", help="frames per render unit (default: whole "
                        "sequences, cut when there are fewer sequences than workers)")
    parser.add_argument("--retries", type=int, default=2, metavar="N", help="attempts after a unit crashes "
                        "(default 2)")
    parser.add_argument("--overwrite", action="store_true",
                        help="render sequences again that the output root holds from another recipe")
    parser.add_argument("--verbose", action="store_true", help="show Blender's output (default: DIR/logs/)")


def _add_batch_arguments(parser, count_required: bool):
    parser.add_argument("--count", type=int, required=count_required, default=None if count_required else 100,
                        metavar="N", help="number of sequences" + ("" if count_required else
                                                                   " of a batch recipe (default 100)"))
    parser.add_argument("--seed", type=int, default=0, metavar="S",
                        help="batch seed: the same seed gives the same sequences (default 0)")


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


def _load(path, overrides, count=None, seed=0) -> tuple[bool, list[dict]]:
    """(whether it is a batch recipe, its resolved recipes): a recipe's one sequence, or with ``count`` a batch
    recipe's sequences (without, a batch recipe is an error)."""
    from blendgen.batch import is_batch, resolve_batch
    from blendgen.recipe import RecipeError, resolve_recipe
    from blendgen.recipe.yamlio import load_yaml

    data, lines = load_yaml(path)
    if not is_batch(data):
        return False, [resolve_recipe(data, path, lines, overrides)]
    if count is None:
        raise RecipeError("expected a sequence recipe, got a batch recipe (it has range: or choice: values): "
                          f"render it with blendgen batch {path} --count N -o DIR", file=path)
    return True, [resolved for _, resolved in resolve_batch(path, count, seed, overrides)]


def _span(values) -> str:
    low, high = min(values), max(values)
    return f"{low}" if low == high else f"{low}-{high}"


def _describe(recipes: list[dict]) -> str:
    """e.g. '24 frames at 320x240, 16 samples, 3 drones, 2 birds, 1 aircraft, stereo' (birds and aircraft when
    there are any); ranges over a batch's sequences."""
    width, height = (_span([r["resolution"][i] for r in recipes]) for i in (0, 1))
    views = {"stereo" if r["camera"]["baseline"] else "mono" for r in recipes}
    samples, drones, birds, aircraft = (_span(values) for values in (
        [r["render"]["samples"] for r in recipes], *([len(r[key]) for r in recipes]
                                                     for key in ("drones", "birds", "aircraft"))))
    return (f"{_span([r['frames'] for r in recipes])} frames at {width}x{height}, "
            f"{samples} sample{'s' * (samples != '1')}, {drones} drone{'s' * (drones != '1')}, "
            + (f"{birds} bird{'s' * (birds != '1')}, " if birds != "0" else "")
            + (f"{aircraft} aircraft, " if aircraft != "0" else "") + " or ".join(sorted(views)))


def _validate(args):
    from blendgen.errors import UserError

    status = 0
    for path in args.recipe:
        try:
            batch, recipes = _load(path, render_overrides(args), args.count, args.seed)
        except UserError as error:
            _report(error)
            status = 2
            continue
        if batch:
            print(f"{path}: ok, a batch recipe: {recipes[0]['name']} to {recipes[-1]['name']} (--count "
                  f"{len(recipes)} --seed {args.seed}) are all valid ({_describe(recipes)})")
        else:
            print(f"{path}: ok ({_describe(recipes)})")
    return status


def _render(args):
    from blendgen.orchestrate.runner import run
    from blendgen.recipe.errors import RecipeError

    recipes = [_load(path, render_overrides(args))[1][0] for path in args.recipe]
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
    from blendgen.export.dataset import rendered_sequences
    from blendgen.orchestrate.progress import Progress
    from blendgen.orchestrate.units import Unit

    with confine(args.dataset):
        sequences = rendered_sequences(args.dataset)  # all checked before anything is written
        units = {seq.name: Unit("export", seq.name) for seq in sequences}
        progress = Progress({units[seq.name]: seq.frame_count for seq in sequences})
        try:
            export_dataset(args.dataset, log=progress.message, sequences=sequences,
                           on_frame=lambda name, frame, seconds: progress.frame(units[name], frame, seconds))
        finally:
            progress.close()
    return 0


def _stats(args):
    from blendgen.atomic import confine
    from blendgen.stats import main_stats

    with confine(args.output or args.dataset / "stats"):
        return main_stats(args.dataset, args.reference, args.output, args.pass_name, args.jobs, args.natural_every)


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


def versions() -> str:
    """blendgen's, bpy's and Python's versions (bpy's read from its package, without starting Blender)."""
    from blendgen import __version__, bpy_version

    return (f"blendgen {__version__} (bpy {bpy_version() or 'not installed'}, "
            f"Python {'.'.join(map(str, sys.version_info[:3]))})")


class _Version(argparse.Action):
    def __init__(self, option_strings, dest, **kw):
        super().__init__(option_strings, dest, nargs=0, help="print the blendgen, bpy and Python versions")

    def __call__(self, parser, namespace, values, option_string=None):
        print(versions())
        parser.exit()


def build_parser():
    def paragraph(text):
        return textwrap.fill(text, 79, break_on_hyphens=False)

    parser = _Parser(prog="blendgen", description=paragraph(DESCRIPTION), epilog=EXAMPLES["blendgen"])
    parser.add_argument("--version", action=_Version)
    commands = parser.add_subparsers(title="commands", dest="command", required=True, metavar="COMMAND")

    def command(parent, name, summary, description=None):
        description = paragraph(description or f"{summary[0].upper()}{summary[1:]}.")
        return parent.add_parser(name, help=summary, description=description, epilog=EXAMPLES.get(name))

    validate = command(commands, "validate", "check recipes fully without rendering or writing anything",
                       "Check recipes fully, as render would, without rendering or writing anything. A batch "
                       "recipe (range: or choice: values) is checked in every sequence that blendgen batch "
                       "would draw for --count and --seed; each problem is one line.")
    validate.add_argument("recipe", type=Path, nargs="+", metavar="RECIPE", help="YAML recipes or batch recipes")
    add_override_arguments(validate)
    _add_batch_arguments(validate, count_required=False)
    validate.set_defaults(run=_validate)

    render = command(commands, "render", "render recipes into a dataset root, then export the dataset",
                     "Render recipes (one sequence each) into a dataset root, then export the dataset. "
                     "A live progress bar (a line per frame when not on a terminal) follows the work; "
                     "Blender's own output goes to DIR/logs/.")
    render.add_argument("recipe", type=Path, nargs="+", metavar="RECIPE", help="YAML recipes, one sequence each")
    _add_run_arguments(render)
    render.set_defaults(run=_render)

    batch = command(commands, "batch", "draw N sequences from a batch recipe, render and export them")
    batch.add_argument("recipe", type=Path, metavar="RECIPE", help="YAML batch recipe")
    _add_run_arguments(batch)
    _add_batch_arguments(batch, count_required=True)
    batch.set_defaults(run=_batch)

    export = command(commands, "export", "export the dataset again from its rendered EXRs (no Blender needed)")
    export.add_argument("dataset", type=Path, metavar="DIR", help="dataset root holding renders/<sequence>/")
    export.set_defaults(run=_export)

    stats = command(commands, "stats", "MPI-Sintel-style statistics report of a dataset")
    from blendgen.stats import add_arguments as add_stats_arguments

    add_stats_arguments(stats)
    stats.set_defaults(run=_stats)

    drone = command(commands, "drone", "drone model libraries").add_subparsers(
        title="commands", dest="drone_command", required=True, metavar="COMMAND")
    drone_import = command(drone, "import", "turn a glTF, OBJ or STL drone into a library .blend to link")
    drone_import.add_argument("mesh", type=Path, metavar="MESH", help="a .gltf, .glb, .obj or .stl file")
    drone_import.add_argument("-o", "--output", type=Path, required=True, metavar="LIB", help="library .blend to write")
    drone_import.add_argument("--name", help="collection name (default: the file name)")
    drone_import.add_argument("--scale", type=float, default=1.0, help="metres per file unit (default 1)")
    drone_import.add_argument("--up", choices=["y", "z"], help="the file's up axis (default y for glTF, else z)")
    drone_import.add_argument("--propellers", default="*prop*", metavar="GLOB",
                              help="glob on part names (default *prop*)")
    drone_import.set_defaults(run=_drone_import)

    setup = command(commands, "setup-blender", "install PyYAML into an official Blender's own Python",
                    "Install PyYAML into the Python bundled with an official Blender, once, so that "
                    "blender -b -P blendgen/blender/entry.py -- RECIPE can read recipes (the bpy wheel "
                    "needs no set-up).")
    interpreter = setup.add_mutually_exclusive_group(required=True)
    interpreter.add_argument("blender", nargs="?", type=Path, help="the Blender binary")
    interpreter.add_argument("--python", type=Path, help="or its Python executable itself")
    setup.set_defaults(run=_setup_blender)
    return parser


class _Parser(argparse.ArgumentParser):
    """Usage errors in one line (argparse prints the usage first); descriptions and examples as written."""

    def __init__(self, *args, **kw):
        super().__init__(*args, formatter_class=argparse.RawDescriptionHelpFormatter, **kw)

    def error(self, message):
        self.exit(2, f"blendgen: error: {message} (see {self.prog} --help)\n")


def _report(error) -> None:
    for line in str(error).splitlines():  # one line per problem
        print(f"blendgen: error: {line}", file=sys.stderr)


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    from blendgen.errors import UserError

    try:
        return args.run(args)
    except UserError as error:
        _report(error)
        return 2
    except OSError as error:  # a write failing (full disk, read-only file system) or a file vanishing
        where = f"{error.filename}: " if error.filename else ""
        print(f"blendgen: error: {where}{error.strerror or error}", file=sys.stderr)
        return 2
