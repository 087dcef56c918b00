import numpy as np

from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.pose_scenes import NON_UPRIGHT_KINDS, eval_scene
from omnimanip_cli.sim.tasks import task_ids


def test_non_upright_scene_puts_objects_off_their_base_and_stays_out_of_the_suite():
    assert "non_upright" not in task_ids()
    env = SimEnvironment(eval_scene("non_upright"), image_size=(64, 64), cameras=())
    tilts = {}
    for seed in (0, 1):
        env.build(seed)
        gt = env.ground_truth()
        for obj in env.scene.objects:
            if obj.name in NON_UPRIGHT_KINDS:
                tilts[obj.name] = float(np.degrees(np.arccos(np.clip(gt.object_pose(obj.name)[2, 2], -1, 1))))
    env.close()
    assert tilts and all(t > 12 for t in tilts.values()), tilts
    assert {"bowl_upside_down", "box_tilted"} <= set(tilts)
