"""`blendgen drone import`: glTF/OBJ/STL meshes (made here with trimesh) to a library .blend that recipes link."""

import numpy as np
import pytest
import trimesh

from blendgen import conventions
from blendgen.meshes import MeshError, load_drone
from conftest import blendgen, drone_ids, load_metadata, tiny_recipe, write_recipe

# a drone modelled in centimetres, Y up (as glTF is): a 30 x 6 x 30 cm body, four 16 cm rotor discs 1 cm thick
CORNERS = [(-15, -15), (15, -15), (-15, 15), (15, 15)]  # (x, z) in the file; file -z is Blender +y
SIZE_M = (0.46, 0.46, 0.075)  # x, y, z in Blender, metres


def _parts_y_up():
    parts = {"frame": trimesh.creation.box((30, 6, 30))}
    for k, (x, z) in enumerate(CORNERS):
        disc = trimesh.creation.cylinder(radius=8, height=1, sections=24)  # along the file's z
        disc.apply_transform(trimesh.transformations.rotation_matrix(-np.pi / 2, [1, 0, 0]))  # now along y
        parts[f"prop_{k}"] = disc.apply_translation([x, 4, z])
    return parts


def write_gltf(path):
    scene = trimesh.Scene()
    for name, mesh in _parts_y_up().items():
        scene.add_geometry(mesh, node_name=name, geom_name=f"{name}_mesh")
    scene.export(str(path))
    return path


def write_obj(path, parts):
    """An OBJ file with one ``o`` object per part."""
    lines, offset = [], 1
    for name, mesh in parts.items():
        lines += [f"o {name}", *(f"v {x} {y} {z}" for x, y, z in mesh.vertices),
                  *(f"f {a + offset} {b + offset} {c + offset}" for a, b, c in mesh.faces)]
        offset += len(mesh.vertices)
    path.write_text("\n".join(lines) + "\n")
    return path


def _z_up(parts):
    rotate = trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0])  # (x, y, z) -> (x, -z, y)
    return {name: mesh.copy().apply_transform(rotate) for name, mesh in parts.items()}


@pytest.mark.parametrize("kind", ["glb", "obj"])
def test_load_drone_converts_to_metres_z_up_with_propellers_on_their_axes(tmp_path, kind):
    if kind == "glb":
        drone = load_drone(write_gltf(tmp_path / "drone.glb"), scale=0.01)  # glTF: Y up by default
    else:
        drone = load_drone(write_obj(tmp_path / "drone.obj", _z_up(_parts_y_up())), scale=0.01, up="z")
    assert np.allclose(drone.size, SIZE_M, atol=1e-3)
    assert len(drone.propellers) == 4
    # numbered counter-clockwise from front-left (+y forward), alternating spin
    origins = np.array([p.origin for p in drone.propellers])
    assert np.allclose(origins[:, :2], [[-0.15, 0.15], [-0.15, -0.15], [0.15, -0.15], [0.15, 0.15]], atol=1e-6)
    assert [p.spin for p in drone.propellers] == [1, -1, 1, -1]
    assert [p.name for p in drone.propellers] == ["prop_0", "prop_2", "prop_3", "prop_1"]
    for prop in drone.propellers:  # each disc is centred on its own spin axis
        assert np.allclose(prop.vertices.mean(axis=0)[:2], 0, atol=1e-6)
        assert np.ptp(prop.vertices[:, 2]) == pytest.approx(0.01)


def test_load_drone_stl_is_all_body_and_bad_files_are_one_line_errors(tmp_path):
    path = tmp_path / "hull.stl"
    trimesh.creation.box((0.2, 0.1, 0.05)).export(str(path))
    drone = load_drone(path)
    assert drone.propellers == [] and np.allclose(drone.size, (0.2, 0.1, 0.05))
    with pytest.raises(MeshError, match="cannot read"):
        load_drone(tmp_path / "missing.glb")
    with pytest.raises(MeshError, match="no body left"):
        load_drone(path, propellers="*")
    result = blendgen("drone", "import", tmp_path / "missing.glb", "-o", tmp_path / "x.blend", check=False)
    assert result.returncode == 2 and result.stderr.startswith("blendgen: error: ")
    assert not (tmp_path / "x.blend").exists()


@pytest.fixture(scope="module")
def imported_render(tmp_path_factory):
    folder = tmp_path_factory.mktemp("import")
    library = folder / "custom.blend"
    result = blendgen("drone", "import", write_gltf(folder / "custom.glb"), "-o", library,
                      "--name", "custom", "--scale", "0.01")
    assert "custom_prop_4" in result.stdout
    drone = {"name": "mine", "library": str(library), "collection": "custom", "rpm": 3000,
             "material": "metallic", "flight": {"points": [[0, 0, 1.5], [0.05, 0, 1.5]]}}
    recipe = tiny_recipe(name="imported", frames=3, resolution=[80, 60], render={"samples": 1},
                         camera={"fov": 60, "position": [0, -1.5, 2.0], "look_at": [0, 0, 1.5]},
                         drones=[drone, {**drone, "name": "twin", "flight": {"points": [[0.5, 0.3, 1.4],
                                                                                      [0.5, 0.3, 1.5]]}}])
    blendgen("render", write_recipe(folder, recipe), "-o", folder / "out", "--no-export")
    return folder / "out" / "renders" / "imported"


@pytest.mark.render
def test_linked_import_renders_with_its_ids_and_size_in_metres(imported_render):
    meta = load_metadata(imported_render)
    assert [d["propellers"] for d in meta["drones"]] == [[f"custom_prop_{k}" for k in range(1, 5)]] * 2
    K = np.array(meta["intrinsics"]["left"])
    meshes = np.load(imported_render / "meshes.npz")
    for frame in meta["frames"]:
        index = drone_ids(imported_render, frame["frame"])
        for drone in frame["drones"]:
            x, y = conventions.project(K, np.array([drone["position"]]))[0]
            assert index[round(y), round(x)] == drone["id"]
            body_from_world = np.linalg.inv(np.array(drone["world_from_body"]))
            points = np.concatenate([
                meshes[f"{drone['id']}/{part}/vertices"] @ pose[:3, :3].T + pose[:3, 3]
                for part, pose in ((p, body_from_world @ np.array(m)) for p, m in drone["parts"].items())])
            assert np.allclose(np.ptp(points, axis=0), SIZE_M, atol=2e-3)  # discs: size at any angle


@pytest.mark.render
def test_imported_propellers_spin_about_their_own_axes(imported_render):
    meta = load_metadata(imported_render)
    step = (2 * np.pi * 3000 / 60 / meta["fps"]) % (2 * np.pi)  # rad per frame, wrapped
    for drone in meta["drones"]:
        states = [f["drones"][drone["id"] - 1] for f in meta["frames"]]
        for k, prop in enumerate(drone["propellers"]):
            poses = [np.linalg.inv(np.array(s["world_from_body"])) @ np.array(s["parts"][prop]) for s in states]
            assert all(np.allclose(p[:3, 3], poses[0][:3, 3], atol=1e-6) for p in poses)  # the axis stays put
            assert all(np.allclose(p[:3, 2], [0, 0, 1], atol=1e-6) for p in poses)  # and is the body's up
            angles = np.array([s["propeller_angles"][k] for s in states])
            turns = (np.diff(angles) + np.pi) % (2 * np.pi) - np.pi
            assert np.allclose(np.abs(turns), step, atol=1e-4)
