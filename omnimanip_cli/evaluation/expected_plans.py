"""The stages each simulated task decomposes into, as (active, passive) ground-truth object names.

None as active is the gripper itself (paper 3.1: grasping the teapot has the teapot as passive).
Action words are not compared: a reasoner may say "pull" or "open" for the same stage.
"""

from __future__ import annotations

EXPECTED_STAGES: dict[str, list[tuple[str | None, str | None]]] = {
    "pour_tea": [(None, "teapot"), ("teapot", "cup")],
    "insert_flower": [(None, "flower"), ("flower", "vase")],
    "insert_pen": [(None, "pen"), ("pen", "holder")],
    "recycle_battery": [(None, "battery"), ("battery", "bin")],
    "pick_cup_on_dish": [(None, "cup"), ("cup", "dish")],
    "fit_lid": [(None, "lid"), ("lid", "teapot")],
    "open_drawer": [(None, "cabinet"), (None, "cabinet")],
    "close_drawer": [(None, "cabinet"), (None, "cabinet")],
    "hammer_button": [(None, "hammer"), ("hammer", "button")],
    "press_red_button": [(None, "red_button")],
    "close_laptop": [(None, "laptop"), (None, "laptop")],
    "open_jar": [(None, "jar"), (None, "jar")],
}
