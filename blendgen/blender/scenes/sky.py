"""The outdoor world: sun lamp, physical sky, clouds and the haze towards the horizon, all one world shader.

Clouds are a layer of seeded noise at an altitude, looked up along each view direction: they depend on
the direction alone, so they lie at infinite depth like the sky (flow = the camera's rotation, depth
infinite) and need no volume. Haze (aerial perspective) thickens the world towards the horizon here and
veils surfaces with distance in ``haze.py``: one colour for both, so far terrain melts into the sky.
"""

import math

import bpy
from mathutils import Vector

from blendgen.blender import compat
from blendgen.blender.scenes.nodes import Graph

SKY_SCALE = 0.12  # physical sky radiance -> a daylight sky of about the old flat sky's brightness
NIGHT_SKY = (0.002, 0.003, 0.008)  # dark blue added to the sky: the sky at night is not black
MOON_STRENGTH = 0.02  # moonlight relative to sun_strength
KOSCHMIEDER = 3.912  # ln(50): meteorological visibility is where contrast falls to 2 %
HAZE_HEIGHT = 1500.0  # m, thickness of the hazy layer a view ray crosses towards the horizon
HAZE_BRIGHTNESS = 0.6  # radiance of the haze at full daylight and sky_strength 1 (about the horizon sky's)

# per kind: altitude m, feature size m, stretch (cirrus streaks), edge softness, opacity, sun dimming at
# full cover, brightness of the lit side relative to white paper in the sun
CLOUDS = {
    "cumulus":       dict(altitude=1500, size=900, stretch=1.0, soft=0.04, opacity=1.0, dim=0.7, lit=1.0),
    "stratocumulus": dict(altitude=1200, size=500, stretch=1.8, soft=0.08, opacity=0.95, dim=0.85, lit=0.8),
    "cirrus":        dict(altitude=8000, size=2500, stretch=8.0, soft=0.15, opacity=0.55, dim=0.25, lit=1.1),
    "overcast":      dict(altitude=800, size=3000, stretch=1.5, soft=0.25, opacity=1.0, dim=0.9, lit=0.45),
}


def new_world(scene):
    world = bpy.data.worlds.new("world")
    compat.use_world_nodes(world)
    scene.world = world
    return world.node_tree


def _direction(elevation, azimuth):
    """Unit vector towards compass ``azimuth`` (0 = +y, 90 = +x) at ``elevation`` (degrees)."""
    e, a = math.radians(elevation), math.radians(azimuth)
    return Vector((math.cos(e) * math.sin(a), math.cos(e) * math.cos(a), math.sin(e)))


def _sun_lamp(scene, name, towards, energy, colour):
    light = bpy.data.lights.new(name, type="SUN")
    light.energy, light.color, light.angle = energy, colour, math.radians(1.0)
    lamp = bpy.data.objects.new(name, light)
    lamp.rotation_euler = (-towards).to_track_quat("-Z", "Y").to_euler()  # a sun lamp shines down its -Z
    scene.collection.objects.link(lamp)


def smoothstep(lo, hi, x):
    t = min(1.0, max(0.0, (x - lo) / (hi - lo)))
    return t * t * (3 - 2 * t)


def daylight(spec):
    """0 at night .. 1 with the sun well up: scales what the sun lights (clouds, haze)."""
    return smoothstep(-6.0, 10.0, spec["sun_elevation"])


def sun_colour(elevation):
    warm = smoothstep(0.0, 30.0, elevation)
    return (1.0, 0.55 + 0.45 * warm, 0.3 + 0.7 * warm)


def haze_colour(spec):
    """The haze's radiance: its colour lit by the day (a little at night)."""
    light = spec["sky_strength"] * HAZE_BRIGHTNESS * max(daylight(spec), 0.01)
    return tuple(c * light for c in spec["haze"]["color"])


def sun_and_sky(scene, spec, rng):
    """Physical sky (Sky Texture, no sun disc: the lamp is the sun) plus a sun lamp that dims and reddens
    towards the horizon, and dims under the clouds; with the sun below the horizon a dim moon opposite it and
    a dark blue sky. Clouds and haze as the module says; cloud shapes drawn from ``rng`` (only with clouds,
    so a cloudless scene draws what it always drew)."""
    elevation, azimuth = spec["sun_elevation"], spec["sun_azimuth"]
    tree = new_world(scene)
    # the sky is smooth (the sun is the lamp): rays bounced off the surfaces find it as well as sampling it
    # as a light would (the same noise at 16 samples), which cost an outdoor scene 6-16 % of its render time
    # (a shadow ray and a sky evaluation at every hit) and took an importance map to build
    scene.world.cycles.sampling_method = "NONE"
    g = Graph(tree)
    sky = g.node("ShaderNodeTexSky")
    brightness = compat.use_physical_sky(sky)
    sky.sun_disc = False
    sky.sun_elevation, sky.sun_rotation = math.radians(elevation), math.radians(azimuth)
    colour = g.vector("ADD", g.scale(sky.outputs["Color"], spec["sky_strength"] * SKY_SCALE * brightness),
                      tuple(c * spec["sky_strength"] for c in NIGHT_SKY))
    view = g.vector("NORMALIZE", g.node("ShaderNodeTexCoord").outputs["Generated"])
    up = g.xyz(view)["Z"]
    cover = spec["clouds"]["cover"]
    kind = CLOUDS[spec["clouds"]["kind"]]
    seen = colour
    if cover > 0:
        seen = _clouds(g, colour, view, up, spec, kind, rng)
    if spec["haze"]["visibility"] is not None:
        path = g.math("DIVIDE", HAZE_HEIGHT, g.math("MAXIMUM", up, 1e-4))
        veil = g.math("SUBTRACT", 1.0, g.math("EXPONENT", g.math("MULTIPLY", path,
                                                                  -KOSCHMIEDER / spec["haze"]["visibility"])))
        colour, seen = g.mix(veil, colour, haze_colour(spec)), g.mix(veil, seen, haze_colour(spec))
    # the clouds for camera rays only: Cycles skips a mix shader's unused side, so light bouncing off the
    # ground does not pay for the cloud noise (the lamp's dimming stands for their shade)
    lighting = tree.nodes["Background"]
    g.set(lighting.inputs["Color"], colour)
    camera = g.node("ShaderNodeBackground", {"Color": seen, "Strength": 1.0})
    world = g.node("ShaderNodeMixShader", {"Fac": g.node("ShaderNodeLightPath").outputs["Is Camera Ray"]})
    g.set(world.inputs[1], lighting.outputs[0])
    g.set(world.inputs[2], camera.outputs[0])
    g.set(tree.nodes["World Output"].inputs["Surface"], world.outputs[0])
    shade = 1.0 - kind["dim"] * cover
    if elevation > -1.0:  # the lamp fades out from 8 deg above to 1 deg below the horizon
        energy = spec["sun_strength"] * smoothstep(-1.0, 8.0, elevation) * shade
        _sun_lamp(scene, "sun", _direction(elevation, azimuth), energy, sun_colour(elevation))
    if elevation < 0:
        _sun_lamp(scene, "moon", _direction(max(20.0, -elevation), (azimuth + 180.0) % 360.0),
                  spec["sun_strength"] * MOON_STRENGTH * shade, (0.7, 0.8, 1.0))


def _clouds(g, sky, view, up, spec, kind, rng):
    """The sky seen through a seeded cloud layer: cover sets how much of the noise is cloud; each cloud is
    brighter where less cloud lies between it and the sun."""
    offset = tuple(rng.uniform(-1e4, 1e4) for _ in range(3))
    turn = math.radians(rng.uniform(0.0, 180.0))  # the streaks' direction
    stretch = kind["stretch"]
    # the point of the cloud layer this ray passes, in metres, rotated and stretched into streaks
    layer = g.scale(view, g.math("DIVIDE", kind["altitude"], g.math("MAXIMUM", up, 0.02)))
    axes = g.xyz(layer)
    along = g.math("ADD", g.math("MULTIPLY", axes["X"], math.cos(turn)), g.math("MULTIPLY", axes["Y"], math.sin(turn)))
    across = g.math("SUBTRACT", g.math("MULTIPLY", axes["Y"], math.cos(turn)),
                    g.math("MULTIPLY", axes["X"], math.sin(turn)))
    point = g.node("ShaderNodeCombineXYZ", {"X": g.math("DIVIDE", along, stretch), "Y": across}).outputs[0]
    point = g.vector("ADD", g.scale(point, 1.0 / kind["size"]), offset)
    sun = _direction(max(spec["sun_elevation"], 5.0), spec["sun_azimuth"])
    towards_sun = (sun.x * 0.15, sun.y * 0.15, 0.0)  # a fifth of a cloud towards the sun
    threshold = 0.72 - 0.49 * spec["clouds"]["cover"]  # calibrated: about `cover` of the sky is cloud

    def density(at, detail):
        noise = g.node("ShaderNodeTexNoise", {"Vector": at, "Scale": 1.0, "Detail": detail, "Roughness": 0.55},
                       noise_dimensions="2D")  # the layer is a plane: 2D noise, half the cost of 3D
        return g.smoothstep(threshold - kind["soft"], threshold + kind["soft"], noise.outputs["Fac"])

    here = g.math("MULTIPLY", density(point, 6.0), kind["opacity"])
    here = g.math("MULTIPLY", here, g.smoothstep(0.0, 0.06, up))  # thinning out into the horizon
    # the shade needs the cloud's shape, not its frayed edge: half the octaves, half the cost
    shadowed = density(g.vector("ADD", point, towards_sun), 3.0)
    light = (1.0 - spec["clouds"]["cover"] * kind["dim"] * 0.5) * kind["lit"]
    paper = spec["sun_strength"] / math.pi * daylight(spec) * light  # white paper in the sun
    bright = tuple(c * paper for c in sun_colour(spec["sun_elevation"]))
    dark = tuple(c * 0.45 for c in bright)
    cloud = g.vector("ADD", g.mix(shadowed, bright, dark), g.scale(sky, 0.3))  # plus skylight on the cloud
    return g.mix(here, sky, cloud)
