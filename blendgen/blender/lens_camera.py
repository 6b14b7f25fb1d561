"""A camera with a lens (``camera.lens``): a Cycles custom (OSL) camera casting each pixel's distorted ray.

The shader inverts the lens model of blendgen/lens.py with the same Newton steps: raster position (0..1,
y up) -> pixel (x, y) of the standard resolution (integer centres, y down) -> normalised distorted
coordinates -> the undistorted ray (x, y, 1), returned in Cycles' camera frame (x right, y up, z forward).
Pixels are those of the standard resolution whatever the render's, so a super-resolved render samples
the sub-pixel centres of the same lens. The lens's numbers are written into the shader's source; its
bytecode is compiled with Cycles' OSL compiler and stored on the camera (no shader parameters: the
bpy wheel lacks the ``oslquery`` module Blender's parameter update needs). Cycles then stores the
distance along each ray in the Depth pass (radial depth), which the exporter turns into planar depth.
"""

import hashlib
import tempfile
from pathlib import Path

from cycles import osl

from blendgen.lens import MODELS, NEWTON_STEPS, Lens
from blendgen.errors import UserError

_HEAD = """shader blendgen_lens(output point position = 0.0, output vector direction = 0.0,
                     output color throughput = 1.0)
{{
    point raster = camera_shader_raster_position();
    float xd = (raster[0] * {width} - 0.5 - {cx}) / {fx};
    float yd = ((1.0 - raster[1]) * {height} - 0.5 - {cy}) / {fy};
    float x = xd;
    float y = yd;
"""
_BROWN_CONRADY = """    for (int i = 0; i < {steps}; i++) {{
        float r2 = x * x + y * y;
        float radial = 1.0 + r2 * ({k1} + r2 * ({k2} + r2 * {k3}));
        float dradial = {k1} + r2 * (2.0 * {k2} + r2 * 3.0 * {k3});
        float fx = x * radial + 2.0 * {p1} * x * y + {p2} * (r2 + 2.0 * x * x) - xd;
        float fy = y * radial + {p1} * (r2 + 2.0 * y * y) + 2.0 * {p2} * x * y - yd;
        float a = radial + 2.0 * x * x * dradial + 2.0 * {p1} * y + 6.0 * {p2} * x;
        float b = 2.0 * x * y * dradial + 2.0 * {p1} * x + 2.0 * {p2} * y;
        float c = radial + 2.0 * y * y * dradial + 6.0 * {p1} * y + 2.0 * {p2} * x;
        float det = a * c - b * b;
        float nx = x - (c * fx - b * fy) / det;
        y = y - (a * fy - b * fx) / det;
        x = nx;
    }}
"""
_FISHEYE = """    float theta_d = hypot(xd, yd);
    float theta = theta_d;
    for (int i = 0; i < {steps}; i++) {{
        float t2 = theta * theta;
        float value = theta * (1.0 + t2 * ({k1} + t2 * ({k2} + t2 * ({k3} + t2 * {k4})))) - theta_d;
        float slope = 1.0 + t2 * (3.0 * {k1} + t2 * (5.0 * {k2} + t2 * (7.0 * {k3} + t2 * 9.0 * {k4})));
        theta = theta - value / slope;
    }}
    if (theta_d > 0.0) {{
        x = xd * tan(theta) / theta_d;
        y = yd * tan(theta) / theta_d;
    }}
"""
_TAIL = """    direction = normalize(vector(x, -y, 1.0));
}
"""


def shader_source(lens: Lens, width: int, height: int) -> str:
    """The OSL source of the camera shader of ``lens`` for a W x H image."""
    K = lens.K
    numbers = {"width": width, "height": height, "fx": K[0, 0], "fy": K[1, 1], "cx": K[0, 2], "cy": K[1, 2],
               "steps": NEWTON_STEPS}
    numbers.update(zip(MODELS[lens.model], lens.distortion))
    text = {key: repr(float(v)) if key != "steps" else str(v) for key, v in numbers.items()}
    body = _BROWN_CONRADY if lens.model == "brown_conrady" else _FISHEYE
    return (_HEAD + body).format(**text) + _TAIL


def use_lens(camera_data, lens: Lens, width: int, height: int) -> None:
    """Turn a Blender camera into the custom camera of ``lens`` (a distorting one)."""
    with tempfile.TemporaryDirectory() as folder:
        source = Path(folder) / "blendgen_lens.osl"
        source.write_text(shader_source(lens, width, height))
        ok, compiled = osl.osl_compile(str(source), lambda kinds, message: None)
        try:
            if not ok:
                raise UserError(f"camera.lens: Cycles could not compile the lens shader ({source.name})")
            bytecode = Path(compiled).read_text()
        finally:
            Path(compiled).unlink(missing_ok=True)
    camera_data.type = "CUSTOM"
    camera_data.custom_bytecode = bytecode
    camera_data.custom_bytecode_hash = hashlib.md5(bytecode.encode(), usedforsecurity=False).hexdigest()
