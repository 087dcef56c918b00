# Task grammar of the rules reasoner. Each task lists word patterns, tried in order (longer first);
# {slot} captures a noun phrase ([colour]* noun, a substance, or a part word for {part}). Stage
# templates name slots with $slot; active null = the robot's gripper. $grasp_part is the grasp part
# of the stage's passive object (objects.yaml), unless the instruction named a {part}.
# implied: objects a task needs that the instruction does not name (recycle -> the recycling bin).
# by_articulation: stages chosen by the object's articulation (objects.yaml) instead of `stages`.
# relations: slot -> [relation, anchor slot], a match cost term between the two instances.
version: 1
fillers: [the, a, an, please, some, this, that, its, then]
max_match_cost: 2.0   # a noun whose best instance costs more is "not in the scene"

tasks:
  - id: pour
    patterns: ["pour {active} into {passive}", "pour {active} in {passive}", "pour {active} onto {passive}",
               "pour from {active} into {passive}"]
    stages:
      - {action: grasp, active: null, passive: $active, part: $grasp_part}
      - {action: pour, active: $active, passive: $passive, part: null}

  - id: insert
    patterns: ["insert {active} into {passive}", "insert {active} in {passive}", "stick {active} into {passive}",
               "put {active} into {passive}", "put {active} in {passive}", "place {active} in {passive}"]
    stages:
      - {action: grasp, active: null, passive: $active, part: $grasp_part}
      - {action: insert, active: $active, passive: $passive, part: null}

  - id: recycle
    patterns: ["recycle {active}", "throw away {active}", "throw {active} away", "discard {active}",
               "dispose of {active}", "put {active} in recycling bin"]
    implied: {passive: recycling bin}
    stages:
      - {action: grasp, active: null, passive: $active, part: $grasp_part}
      - {action: place, active: $active, passive: $passive, part: null}

  - id: pick_up
    patterns: ["pick up {object} on {support}", "pick up {object} from {support}", "pick {object} up from {support}",
               "lift {object} off {support}", "lift {object} from {support}",
               "pick up {object}", "pick {object} up", "lift {object}", "grab {object}", "grasp {object}"]
    relations: {object: ["on", support]}   # the object stands on the support: disambiguates among cups
    stages:
      - {action: grasp, active: null, passive: $object, part: $grasp_part}
      - {action: lift, active: $object, passive: $support, part: null}

  - id: fit
    patterns: ["fit {active} onto {passive}", "fit {active} on {passive}", "put {active} onto {passive}",
               "put {active} on {passive}", "place {active} onto {passive}", "place {active} on {passive}",
               "cover {passive} with {active}"]
    stages:
      - {action: grasp, active: null, passive: $active, part: $grasp_part}
      - {action: fit, active: $active, passive: $passive, part: null}

  - id: open
    patterns: ["open {part} of {object}", "pull out {object}", "pull {object} open", "open {object}", "unscrew {object}"]
    by_articulation:
      prismatic:
        - {action: grasp, active: null, passive: $object, part: $grasp_part}
        - {action: pull, active: null, passive: $object, part: $grasp_part}
      hinge:
        - {action: grasp, active: null, passive: $object, part: $grasp_part}
        - {action: rotate, active: null, passive: $object, part: $grasp_part}
      screw:
        - {action: grasp, active: null, passive: $object, part: $grasp_part}
        - {action: rotate, active: null, passive: $object, part: $grasp_part}

  - id: close
    patterns: ["close {part} of {object}", "shut {part} of {object}", "push in {object}", "push {object} closed",
               "close {object}", "shut {object}"]
    by_articulation:
      # closing pushes the part home; no grasp needed (as the simulated oracles do it)
      prismatic:
        - {action: push, active: null, passive: $object, part: $grasp_part}
      hinge:
        - {action: push, active: null, passive: $object, part: $grasp_part}
      screw:
        - {action: grasp, active: null, passive: $object, part: $grasp_part}
        - {action: rotate, active: null, passive: $object, part: $grasp_part}

  - id: hammer
    patterns: ["hit {passive} with {active}", "strike {passive} with {active}", "hammer {passive} with {active}",
               "hammer {passive}"]
    implied: {active: hammer}
    stages:
      - {action: grasp, active: null, passive: $active, part: $grasp_part}
      - {action: hammer, active: $active, passive: $passive, part: null}

  - id: press
    patterns: ["press {object}", "push down {object}", "tap {object}", "push {object}"]
    stages:
      - {action: press, active: null, passive: $object, part: $grasp_part}

parts: [handle, lid, knob, spout, stem, cap, top, door, drawer, opening, rim, head]
