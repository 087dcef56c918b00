"""The OmniManip paper's numbers (CVPR 2025), for the report's columns beside ours.

All are real-robot trials (10 per cell, GPT-4o): facts carried over from its tables, not measurements of
this project. Table 1: successes out of 10 per task with closed-loop and open-loop planning; Table 2:
successes out of 10 on `recycle_battery` per camera elevation, OmniManip and ReKep; Table 3: success rate
and RRC iterations with principal-axis and uniform direction sampling on two tasks.
"""

from __future__ import annotations

TRIALS = 10
TABLE1_CLOSED_LOOP = {
    "pour_tea": 7, "insert_flower": 6, "insert_pen": 7, "recycle_battery": 8, "pick_cup_on_dish": 8, "fit_lid": 5,
    "open_drawer": 6, "close_drawer": 8, "hammer_button": 4, "press_red_button": 7, "close_laptop": 6, "open_jar": 6,
}
TABLE1_OPEN_LOOP = {
    "pour_tea": 6, "insert_flower": 4, "insert_pen": 5, "recycle_battery": 6, "pick_cup_on_dish": 7, "fit_lid": 3,
    "open_drawer": 4, "close_drawer": 6, "hammer_button": 2, "press_red_button": 6, "close_laptop": 4, "open_jar": 5,
}
# which of our ablations each Table 1 column is
TABLE1_COLUMNS = {"none": ("closed-loop", TABLE1_CLOSED_LOOP), "open_loop_planning": ("open-loop", TABLE1_OPEN_LOOP)}

TABLE2_TASK = "recycle_battery"
TABLE2 = {
    "OmniManip": {0.0: 7, 25.0: 8, 45.0: 8, 75.0: 7, 90.0: 7},
    "ReKep": {0.0: 0, 25.0: 1, 45.0: 3, 75.0: 5, 90.0: 7},
}

# sampling strategy -> task -> (success rate, mean RRC iterations)
TABLE3 = {
    "none": {"recycle_battery": (0.8, 1.7), "pour_tea": (0.7, 1.8)},  # principal axes (OmniManip)
    "uniform_sampling": {"recycle_battery": (0.5, 1.8), "pour_tea": (0.3, 3.4)},
}
