"""The few API and behaviour differences between Blender 4.5 LTS and 5.x that blendgen touches."""

import bpy
from bpy_extras import anim_utils

BLENDER_VERSION = bpy.app.version_string


def fcurves(id_with_animation):
    """F-curves of an ID's assigned action (layered actions keep them in a channel bag)."""
    anim = id_with_animation.animation_data
    bag = anim_utils.action_get_channelbag_for_slot(anim.action, anim.action_slot)
    return bag.fcurves


def node_material(name):
    """A new node-based material (Blender 5 materials always use nodes; 4.5 needs the switch)."""
    material = bpy.data.materials.new(name)
    if bpy.app.version < (5, 0, 0):
        material.use_nodes = True
    return material


def use_world_nodes(world):
    if bpy.app.version < (5, 0, 0):
        world.use_nodes = True


def keep_motion_vectors(first_layer):
    """Cycles from 5.1 on (seen in 5.3.1; 4.5 and 5.0 are fine) syncs the camera's and objects' motion only
    when the first view layer it renders has a Vector pass: otherwise a later layer's Vector pass holds each
    pixel's own raster position instead of its motion. A Vector pass in the first layer too keeps it right."""
    if bpy.app.version >= (5, 1, 0):
        first_layer.use_pass_vector = True


def use_multilayer_exr(image_settings):
    """Lossless multilayer EXR holding every enabled pass: colour (Combined) in half float, which
    Blender 4.5 and 5 apply to colour passes only; Depth, Vector and Object Index stay float32."""
    if hasattr(image_settings, "media_type"):  # Blender 5
        image_settings.media_type = "MULTI_LAYER_IMAGE"
    image_settings.file_format = "OPEN_EXR_MULTILAYER"
    image_settings.color_depth = "16"
    image_settings.exr_codec = "ZIP"


def use_png(image_settings):
    """8-bit RGB PNG with the scene's view transform applied."""
    if hasattr(image_settings, "media_type"):
        image_settings.media_type = "IMAGE"
    image_settings.file_format = "PNG"
    image_settings.color_mode = "RGB"
    image_settings.color_depth = "8"
    image_settings.compression = 15


def use_rgb_exr(image_settings):
    """Lossless single-layer EXR of the image (Combined) in linear light, RGB in half float."""
    if hasattr(image_settings, "media_type"):
        image_settings.media_type = "IMAGE"
    image_settings.file_format = "OPEN_EXR"
    image_settings.color_mode = "RGB"
    image_settings.color_depth = "16"
    image_settings.exr_codec = "ZIP"


# the physical Sky Texture model of each version, with its radiance relative to 4.5's NISHITA
# (Blender 5's multiple-scattering sky is about twice as bright at the same strength)
PHYSICAL_SKIES = {"MULTIPLE_SCATTERING": 2.0, "NISHITA": 1.0}


def use_physical_sky(sky_node):
    """Switch a Sky Texture node to the physical model ('MULTIPLE_SCATTERING' in 5, 'NISHITA' in 4.5);
    returns the strength factor that makes it as bright as 4.5's NISHITA."""
    available = {item.identifier for item in sky_node.bl_rna.properties["sky_type"].enum_items}
    sky_node.sky_type = next(t for t in PHYSICAL_SKIES if t in available)
    return 1.0 / PHYSICAL_SKIES[sky_node.sky_type]
