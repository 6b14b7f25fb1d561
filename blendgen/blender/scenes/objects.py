"""``scene.objects``: static textured boxes and planes (occluders, calibration targets) in any scene."""

import math

from blendgen.blender.scenes.geometry import box, noise_material, plain_material, plane


def add_objects(scene, specs):
    for index, spec in enumerate(specs):
        name = f"object_{index:02d}_{spec['shape']}"
        material = (noise_material(name, spec["color"], spec["texture_scale"]) if spec["texture"] == "noise"
                    else plain_material(name, spec["color"]))
        make = box if spec["shape"] == "box" else plane
        obj = make(name, spec["size"], material, scene.collection)
        obj.location = spec["position"]
        obj.rotation_euler = [math.radians(a) for a in spec["rotation"]]
