"""Build the scene for a validated recipe, write its metadata and the .blend, render its frames."""

import json
import math
import os
import random
import shutil
import warnings
from pathlib import Path

import bpy

from blendgen.atomic import atomic_write, make_folder, temporary
from blendgen.blender import drone_models, flight, metadata, movers, propellers, render, wings
from blendgen.blender.cameras import add_observer
from blendgen.blender.drones import add_drone
from blendgen.blender.scenes import build_environment, finish_environment
from blendgen.errors import BlendgenWarning, recipe_key
from blendgen.formats.npz import write_npz
from blendgen.recipe import aircraft, birds, family
from blendgen.recipe.family import DYNAMICS
from blendgen.recipe.schema import flyers as recipe_flyers

LIBRARY_NAME = "drones.blend"


# the generated library's collection of a design, per list of the recipe
COLLECTIONS = {"drones": family.collection_name, "birds": birds.collection_name,
               "aircraft": aircraft.collection_name}


def _drone_source(key, spec, built_in):
    """(library path, collection, label for the metadata) of a drone, bird or aircraft spec."""
    if spec.get("library"):
        return spec["library"], spec["collection"], spec["library"]
    return built_in, COLLECTIONS[key](spec["model"], spec["design"]), LIBRARY_NAME


def _flyers(recipe):
    """(spec, object class, list key, recipe key) of every drone, bird and aircraft: their ids count 1, 2,
    ... in this order."""
    counts: dict[str, int] = {}
    out = []
    for key, spec, object_class in recipe_flyers(recipe):
        counts[key] = counts.get(key, -1) + 1
        out.append((spec, object_class, key, f"{key}[{counts[key]}]"))
    return out


def _attitude(drone, seed, key):
    """The dynamic attitude of a drone (a user library's flies as a multirotor), or None when level."""
    spec = drone.spec
    if spec["attitude"] == "level":
        return None
    dynamics = DYNAMICS[spec["design"]["kind"]] if spec.get("design") else "thrust"
    return flight.Attitude(drone.root, dynamics, spec["flight"]["yaw"], spec["max_tilt"], spec["attitude_jitter"],
                           f"{seed}/{spec['name']}/attitude", key)


def build_scene(recipe, render_dir, library=None):
    """Reset Blender and assemble the recipe's scene; returns (scene, views, drones), the drones being
    every flying object, drones, birds then aircraft. The designs of the drone family, the birds and the
    aircraft that the recipe uses are generated into ``library`` (default: render_dir / drones.blend), one
    collection each, and linked from there."""
    library = Path(library or render_dir / LIBRARY_NAME)
    bpy.ops.wm.read_factory_settings(use_empty=True)  # an earlier sequence's models would rename the new ones
    flyers = [(spec, object_class, path, _drone_source(key, spec, library))
              for spec, object_class, key, path in _flyers(recipe)]
    designs = {collection: spec["design"] for spec, _, _, (_, collection, _) in flyers if not spec.get("library")}
    if designs:
        with atomic_write(library) as temp, render.blender_writes(library):
            drone_models.write_library(temp, designs)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    render.configure(scene, recipe)
    build_environment(scene, recipe)
    views = add_observer(scene, recipe)
    scene.camera = views["left"]
    rng = random.Random(recipe["seed"])
    drones = []
    for drone_id, (spec, object_class, key, (source, collection, label)) in enumerate(flyers, start=1):
        with recipe_key(key):
            first_index = 1 + sum(len(d.parts) for d in drones)
            drone = add_drone(scene, spec, drone_id, object_class, first_index, source, collection, label)
            path = flight.make_path(f"path_{spec['name']}", spec["flight"]["points"], spec["flight"]["smooth"],
                                    scene.collection)
            flight.fly(drone.root, path, spec["flight"], recipe["fps"], recipe["frames"],
                       turn=spec["attitude"] == "level")
            for prop, direction in drone.propellers:  # a helicopter's tail rotor is geared to its main rotor
                propellers.spin(prop, spec["rpm"] * prop.get(drone_models.GEAR_PROPERTY, 1.0), recipe["fps"],
                                direction, rng.uniform(0.0, 2.0 * math.pi))
            beat = random.Random(f"{recipe['seed']}/{spec['name']}/flap").uniform(0.0, 2.0 * math.pi)
            for wing in drone.wings:  # one phase for all of a bird's wings: they beat together
                wings.flap(wing, spec["flap_hz"], spec["flap_amplitude"], recipe["fps"], beat)
        drones.append(drone)
    movers.start(scene, 1 + sum(len(d.parts) for d in drones), recipe["fps"])
    attitudes = (_attitude(d, recipe["seed"], key) for d, (_, _, key, _) in zip(drones, flyers))
    flight.orient(scene, [a for a in attitudes if a], recipe["fps"], recipe["frames"])
    finish_environment(recipe, skip={render.DATA_MATERIAL})
    _remove_scripts()
    _warn_missing_files()
    return scene, views, drones


def _warn_missing_files():
    """Say which files that user .blend files refer to are missing (Blender only mentions them in its output):
    a missing image renders magenta, a missing library's objects are not there."""
    for library in bpy.data.libraries:
        if not os.path.isfile(bpy.path.abspath(library.filepath)):
            warnings.warn(f"library {library.filepath} is missing: what the scene links from it is not there",
                          BlendgenWarning)
    for image in bpy.data.images:
        if image.source in ("FILE", "SEQUENCE", "MOVIE") and image.packed_file is None:
            path = bpy.path.abspath(image.filepath, library=image.library)
            if not os.path.isfile(path):
                source = f" (in {image.library.filepath})" if image.library else ""
                warnings.warn(f"image {image.name!r}{source} is missing its file {path}: it renders magenta",
                              BlendgenWarning)


def _remove_scripts():
    """Drop every text block and driver that user files brought in (blendgen makes none): blendgen never
    runs them (Blender's auto-run is off), and so scene.blend cannot run them either when a Blender with
    auto-run on opens it."""
    for text in list(bpy.data.texts):
        bpy.data.texts.remove(text)
    for kind in ("objects", "meshes", "materials", "node_groups", "worlds", "scenes", "shape_keys", "lights",
                 "cameras", "curves", "collections"):
        for block in getattr(bpy.data, kind):
            for owner in (block, getattr(block, "node_tree", None)):
                animation = getattr(owner, "animation_data", None)
                if animation is not None and not owner.library:
                    for driver in list(animation.drivers):
                        animation.drivers.remove(driver)


def _write_json(path, data):
    with atomic_write(path) as temp:
        Path(temp).write_text(json.dumps(data, indent=1))


def _write_setup(scene, recipe, render_dir, views, drones):
    """The sequence's own files: metadata.json, meshes.npz and scene.blend."""
    _write_json(render_dir / "metadata.json", metadata.collect(scene, recipe, views, drones))
    with atomic_write(render_dir / "meshes.npz") as temp:
        write_npz(temp, metadata.mesh_arrays(drones))
    scene.frame_set(scene.frame_start)
    # saved under a fresh name, then renamed: Blender keeps an earlier file it saves over as scene.blend1
    with atomic_write(render_dir / "scene.blend") as temp, render.blender_writes(render_dir / "scene.blend"):
        bpy.ops.wm.save_as_mainfile(filepath=str(temp), relative_remap=True, copy=True)


def render_sequence(recipe, out_root, log=print, frames=None, setup=True, threads=None, on_frame=None):
    """Render ``recipe`` into ``out_root/renders/<name>/``; returns that folder.

    ``frames`` (frame numbers) renders a part of the sequence (default: all); ``setup`` writes the
    sequence's own files (metadata.json, meshes.npz, scene.blend, drones.blend) too: the unit rendering
    frame 1 does. ``threads`` caps Cycles' CPU threads; ``on_frame(frame, seconds)`` follows progress.
    """
    out_root = Path(out_root)
    render_dir = out_root / "renders" / recipe["name"]
    created = next((p for p in [*render_dir.parents][::-1] + [render_dir] if not p.exists()), None)
    make_folder(render_dir)
    # a unit without setup links a copy of its own of the built-in models (drones.blend is the setup unit's),
    # under a temporary name that a crash leaves for atomic.remove_temporaries
    with temporary(render_dir / LIBRARY_NAME) as private:
        try:
            scene, views, drones = build_scene(recipe, render_dir, library=None if setup else private)
        except Exception:
            if created is not None:  # leave no half-made output behind
                shutil.rmtree(created, ignore_errors=True)
            raise
        if threads:
            scene.render.threads_mode, scene.render.threads = "FIXED", threads
        flock = "".join(f"{len(recipe[key])} {key}, " for key in ("birds", "aircraft") if recipe[key])
        log(f"blendgen: {recipe['name']}: {len(recipe['drones'])} drones, {flock}{len(views)} views, "
            f"{recipe['frames']} frames at {recipe['resolution'][0]}x{recipe['resolution'][1]}, "
            f"{recipe['render']['samples']} samples "
            f"on the {render.device_name(scene)}")
        if setup:
            _write_setup(scene, recipe, render_dir, views, drones)
        frames = range(1, recipe["frames"] + 1) if frames is None else frames
        render.render_frames(scene, views, render_dir, frames, log,
                             final=recipe["render"] if recipe["render"]["final"]["enabled"] else None,
                             supersample=recipe["ground_truth"]["supersample"], on_frame=on_frame)
    return render_dir
