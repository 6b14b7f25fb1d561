"""Height-field terrain: seeded fractal value noise, flat around the origin where the recipes fly and
rising into hills beyond; a grid whose cells grow with the distance (fine near the camera, tens of metres
at the kilometres-far edge), so the horizon is real terrain at little cost."""

import numpy as np

from blendgen.blender.scenes.geometry import mesh_object

GRID = 257  # vertices per side
OCTAVES = 5


class Heights:
    """z(x, y) in metres: ``relief`` times fractal noise of features ``hill_size`` m, 0 within
    ``flat_radius`` of the origin and full from three times that on."""

    def __init__(self, spec, rng):
        self.relief, self.size, self.flat = spec["relief"], spec["hill_size"], spec["flat_radius"]
        extent = spec["terrain_size"] / self.size + 2
        generator = np.random.default_rng(rng.getrandbits(32))
        self.lattices = [generator.random((int(extent * 2**o) + 3,) * 2) for o in range(OCTAVES)]
        self.half = spec["terrain_size"] / 2

    def __call__(self, x, y):
        x, y = np.asarray(x, float), np.asarray(y, float)
        total = np.zeros(np.broadcast(x, y).shape)
        for octave, lattice in enumerate(self.lattices):
            frequency = 2**octave / self.size
            u, v = (x + self.half) * frequency, (y + self.half) * frequency
            i, j = np.floor(u).astype(int), np.floor(v).astype(int)
            fu, fv = u - i, v - j
            fu, fv = fu * fu * (3 - 2 * fu), fv * fv * (3 - 2 * fv)
            corner = lambda di, dj: lattice[i + di, j + dj]  # noqa: E731
            value = (corner(0, 0) * (1 - fu) + corner(1, 0) * fu) * (1 - fv) + \
                (corner(0, 1) * (1 - fu) + corner(1, 1) * fu) * fv
            total += (value - 0.5) * 0.5**octave
        r = np.hypot(x, y)
        t = np.clip((r - self.flat) / (2 * self.flat), 0.0, 1.0)
        return self.relief * 1.5 * total * t * t * (3 - 2 * t)


def terrain(name, spec, heights, material, collection):
    """The height field as one mesh of ``terrain_size`` m square centred on the origin."""
    u = np.linspace(-1.0, 1.0, GRID)
    axis = spec["terrain_size"] / 2 * np.sign(u) * (0.02 * np.abs(u) + 0.98 * u * u)  # cells grow outwards
    x, y = np.meshgrid(axis, axis, indexing="ij")
    z = heights(x, y)
    corners = np.stack([x, y, z], -1).reshape(-1, 3).tolist()
    index = np.arange(GRID * GRID).reshape(GRID, GRID)
    quads = np.stack([index[:-1, :-1], index[1:, :-1], index[1:, 1:], index[:-1, 1:]], -1).reshape(-1, 4)
    obj = mesh_object(name, corners, quads.tolist(), material, collection)
    obj.data.shade_smooth()
    return obj
