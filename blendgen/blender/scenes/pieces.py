"""Many small parts gathered into one mesh (the houses of a block, the poles and wires of a power line):
one object per kind of thing and group, so a town costs a few objects, not thousands.

Each part brings its corners, faces, a material slot, a colour (the ``colour`` attribute of its corners,
which the materials read, so one material serves every colour) and optionally a (u, v) per face corner in
metres (the ``facade`` UV map, where a facade's windows are laid out). Parts are real geometry at real
size: depth, flow and occlusion stay exact at thin wires and posts.
"""

import math

import bpy
from mathutils import Vector

UV_MAP, COLOUR = "facade", "colour"


def compass(azimuth):
    """Unit vector of the compass direction ``azimuth`` (degrees clockwise from +y, seen from above)."""
    a = math.radians(azimuth)
    return Vector((math.sin(a), math.cos(a), 0.0))


def heading_axes(heading):
    """Unit vectors (along, across) of a horizontal ``heading`` (radians counter-clockwise from +x)."""
    along = Vector((math.cos(heading), math.sin(heading), 0.0))
    return along, Vector((-along.y, along.x, 0.0))


class Pieces:
    def __init__(self):
        self.corners, self.faces, self.slots, self.colours, self.uvs = [], [], [], [], []

    def add(self, corners, faces, slot=0, colour=(1.0, 1.0, 1.0), uvs=None):
        """A part: ``corners`` (x, y, z), ``faces`` indexing them, and with ``uvs`` one list of (u, v) per face."""
        first = len(self.corners)
        self.corners += [tuple(c) for c in corners]
        self.colours += [(*colour, 1.0)] * len(corners)
        for k, face in enumerate(faces):
            self.faces.append(tuple(first + i for i in face))
            self.slots.append(slot)
            self.uvs.append(uvs[k] if uvs else [(0.0, 0.0)] * len(face))

    def box(self, centre, size, heading=0.0, slot=0, colour=(1.0, 1.0, 1.0)):
        """A box of ``size`` (along, across, up) centred on ``centre``, turned to ``heading``."""
        along, across = heading_axes(heading)
        centre = Vector(centre)
        hx, hy, hz = (v / 2 for v in size)
        corners = [centre + along * x + across * y + Vector((0, 0, z))
                   for x in (-hx, hx) for y in (-hy, hy) for z in (-hz, hz)]
        faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
        self.add(corners, faces, slot, colour)

    def tube(self, start, end, r0, r1, sides=5, slot=0, colour=(1.0, 1.0, 1.0)):
        """An open tube from ``start`` (radius r0) to ``end`` (r1)."""
        start, end = Vector(start), Vector(end)
        axis = (end - start).normalized()
        side = axis.orthogonal().normalized()
        other = axis.cross(side)
        corners = [centre + radius * (math.cos(a) * side + math.sin(a) * other)
                   for centre, radius in ((start, r0), (end, r1))
                   for a in (2 * math.pi * k / sides for k in range(sides))]
        self.add(corners, [(k, (k + 1) % sides, sides + (k + 1) % sides, sides + k) for k in range(sides)],
                 slot, colour)

    def polyline(self, points, radius, sides=4, slot=0, colour=(1.0, 1.0, 1.0)):
        """A thin tube through ``points`` (a wire), one segment between each two."""
        for a, b in zip(points, points[1:]):
            self.tube(a, b, radius, radius, sides, slot, colour)

    def object(self, name, materials, collection):
        """The gathered parts as one mesh object with the materials that ``materials`` (functions, called
        only when there are parts) give; None when there are none."""
        if not self.faces:
            return None
        mesh = bpy.data.meshes.new(name)
        mesh.from_pydata(self.corners, [], self.faces)
        for material in materials:
            mesh.materials.append(material())
        mesh.polygons.foreach_set("material_index", self.slots)
        colours = mesh.color_attributes.new(COLOUR, "FLOAT_COLOR", "POINT")
        colours.data.foreach_set("color", [v for c in self.colours for v in c])
        uv = mesh.uv_layers.new(name=UV_MAP)
        uv.data.foreach_set("uv", [v for face in self.uvs for corner in face for v in corner])
        obj = bpy.data.objects.new(name, mesh)
        collection.objects.link(obj)
        return obj
