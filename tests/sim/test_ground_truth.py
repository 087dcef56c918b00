import numpy as np

from omnimanip_cli.sim.environment import SimEnvironment


def test_ground_truth_json_and_meshes() -> None:
    env = SimEnvironment("recycle_battery", image_size=(64, 64), cameras=())
    env.build(3)
    gt = env.ground_truth()
    data = gt.to_json({"bin": "bin.ply"})
    names = [o["name"] for o in data["objects"]]
    assert names[:2] == ["battery", "bin"] and data["mask_labels"]["1"] == "battery"
    battery = data["objects"][0]
    assert battery["role"] == "task" and {"center", "top", "terminals"} <= set(battery["parts"])
    assert battery["canonical_frame"]["extents"][0] > battery["canonical_frame"]["extents"][1]
    assert data["objects"][1]["mesh"] == "bin.ply"
    mesh = gt.mesh("battery")
    centre = gt.part_position("battery", "center")
    assert np.linalg.norm(mesh.bounds.mean(axis=0)[:2] - centre[:2]) < 0.01
    assert abs(mesh.bounds[0, 2]) < 0.003  # lying on the table
