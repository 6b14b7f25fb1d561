"""Drone meshes from a glTF, OBJ or STL file (via trimesh), in blendgen's body frame, for
``blendgen drone import`` (no Blender needed here; blendgen/blender/drone_import.py writes the .blend).

The result is in metres (``scale``: metres per file unit), Z up (glTF files are Y up: converted as
Blender's glTF importer does, (x, y, z) -> (x, -z, y)), centred on its bounding box. Parts whose node
(glTF) or object (OBJ) name matches ``propellers`` are propellers, each with its origin at its
centroid so that it spins about its own vertical axis; everything else is merged into the body.
Propellers are numbered counter-clockwise seen from above, from front-left (+Y is forward), with
alternating spin, so adjacent ones counter-rotate.
"""

from __future__ import annotations

import fnmatch
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # imported where used: trimesh loads slowly and only `drone import` needs it
    import trimesh

from blendgen.errors import UserError

SUFFIXES = (".gltf", ".glb", ".obj", ".stl")
Y_UP_TO_Z_UP = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])


class MeshError(UserError):
    """A mesh file that cannot be turned into a drone."""


@dataclass
class Part:
    name: str  # the file's node or object name
    vertices: np.ndarray  # (V,3) float64, relative to origin, metres
    faces: np.ndarray  # (F,3) int64 triangles
    origin: np.ndarray  # (3,) position in the body frame
    spin: int = 1  # +1 = counter-clockwise seen from above (propellers)


@dataclass
class DroneMeshes:
    body: Part
    propellers: list[Part]

    @property
    def size(self) -> np.ndarray:
        """Bounding-box extent (x, y, z) of the whole drone, metres."""
        points = np.concatenate([p.vertices + p.origin for p in [self.body, *self.propellers]])
        return points.max(axis=0) - points.min(axis=0)


def default_up(path: str | Path) -> str:
    return "y" if Path(path).suffix.lower() in (".gltf", ".glb") else "z"


def _named_meshes(path: Path) -> list[tuple[str, "trimesh.Trimesh"]]:
    import trimesh

    options = {"split_objects": True, "split_groups": True} if path.suffix.lower() == ".obj" else {}
    try:
        scene = trimesh.load(str(path), force="scene", **options)
    except Exception as error:  # trimesh raises many kinds for unreadable files
        raise MeshError(f"{path}: cannot read the mesh ({error})") from None
    meshes = []
    for node in scene.graph.nodes_geometry:
        transform, geometry = scene.graph[node]
        mesh = scene.geometry[geometry]
        if isinstance(mesh, trimesh.Trimesh) and len(mesh.faces):
            meshes.append((str(node), mesh.copy().apply_transform(transform)))
    if not meshes:
        raise MeshError(f"{path}: no triangle meshes in the file")
    return meshes


def load_drone(path: str | Path, scale: float = 1.0, up: str | None = None,
               propellers: str = "*prop*") -> DroneMeshes:
    """The drone in ``path`` (see the module docstring); ``propellers`` is a case-insensitive glob."""
    path = Path(path)
    if path.suffix.lower() not in SUFFIXES:
        raise MeshError(f"{path}: expected a {', '.join(SUFFIXES)} file")
    if not scale > 0:
        raise MeshError(f"--scale: expected a number > 0, got {scale}")
    rotation = Y_UP_TO_Z_UP if (up or default_up(path)) == "y" else np.eye(3)
    parts = [(name, np.asarray(mesh.vertices) @ rotation.T * scale, np.asarray(mesh.faces), mesh)
             for name, mesh in _named_meshes(path)]
    points = np.concatenate([v for _, v, _, _ in parts])
    centre = (points.min(axis=0) + points.max(axis=0)) / 2
    body_v, body_f, props = [], [], []
    for name, vertices, faces, mesh in parts:
        vertices = vertices - centre
        if fnmatch.fnmatchcase(name.lower(), propellers.lower()):
            centroid = mesh.centroid @ rotation.T * scale - centre  # area-weighted surface centroid
            props.append(Part(name, vertices - centroid, faces, centroid))
        else:
            body_f.append(faces + sum(len(v) for v in body_v))
            body_v.append(vertices)
    if not body_v:
        raise MeshError(f"{path}: every part matches the propeller pattern {propellers!r}; no body left")
    props.sort(key=lambda p: math.atan2(-p.origin[0], p.origin[1]) % (2 * math.pi))
    for k, prop in enumerate(props):
        prop.spin = 1 - 2 * (k % 2)
    body = Part("body", np.concatenate(body_v), np.concatenate(body_f), np.zeros(3))
    return DroneMeshes(body, props)
