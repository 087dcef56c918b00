# Affordance knowledge of the rules reasoner: which interaction points and directions a stage acts on, and
# the constraint templates that pair them (paper 3.2). Data, not code: reasoning/rules/affordances.py reads it.
#
# points: per action, per role (active / passive), per part word the stage names (or "default"): selectors
#   tried in order; each selector matches candidates by name ("name:handle"), kind ("kind:opening_center") or
#   tag ("tag:thin_end"). The first selector that matches gives the best point; later matches follow.
# directions: per action and role, direction selectors scored in order (score 1.0, 0.8, 0.6, ...): "up", "down"
#   (canonical +z / -z), "towards:<candidate name or tag>" (the horizontal axis pointing at it), "stick"
#   (a stick's long axis from its thin end to its thick end), "front" (the normal of a side that carries a
#   handle), "hinge" (a hinge line's axis), "outward" (out of a plate's outer face), "handle_approach" (onto a
#   handle from outside, leaning 50 degrees towards the body). Unlisted axes score 0.1. A role may list
#   selectors per part, like points.
#   A gripper's contact stands off its point along the best passive direction (the surface normal there).
# constraints: per action the ordered templates of K_i. distance: [target m, tolerance m], along: distance |
#   passive_direction (negative targets put the active point inside the passive object); angle: [deg, tol].
#   needs: front | hinge keeps a template for objects whose geometry shows that direction. active_direction:
#   from_point takes the direction from the chosen active point through the object's centre (the lower end
#   of a stick goes in first). Articulated motions are in ``motions`` below.
# Numbers are physical priors, not tuned per task: a pour needs the pot tipped past about 110 degrees to empty
# 9 mm tea balls (SIM-NOTES), a button is pressed about a centimetre, a drawer runs out about half its depth.
version: 1

points:
  grasp:
    passive:
      handle: [name:handle, tag:handle, name:front_face, kind:centroid]
      knob: [name:top_part, name:top_center]
      lid: [name:top_part, name:top_center]
      cap: [name:top_part, name:top_center]
      stem: [name:handle, tag:stick, kind:centroid]
      drawer: [name:handle, name:front_face]
      top: [name:top_part, name:top_center]
      default: [kind:centroid]
  lift:
    active: {default: [kind:bottom_center]}
    passive: {default: [kind:top_center]}
  place:
    active: {default: [kind:centroid]}
    passive: {default: [kind:opening_center, kind:top_center]}
  fit:
    active: {default: [kind:bottom_center]}
    passive: {default: [kind:opening_center, kind:top_center]}
  insert:
    active: {default: [tag:thin_end, tag:ends_alike, kind:bottom_center]}
    passive: {default: [kind:opening_center, kind:top_center]}
  pour:
    active: {default: [name:spout_tip, tag:spout, kind:opening_center, kind:top_center]}
    passive: {default: [kind:opening_center, kind:top_center]}
  hammer:
    active: {default: [name:head_bottom, tag:head, tag:thick_end]}
    passive: {default: [name:top_part, name:top_center]}
  press:
    passive: {default: [name:top_part, name:top_center], top: [name:top_part, name:top_center]}
  push:
    passive:
      lid: [name:panel_push, tag:panel, name:top_center]
      handle: [name:handle, name:front_face, tag:handle]
      drawer: [name:front_face, name:handle]
      default: [name:panel_push, name:handle, name:front_face, kind:centroid]
  pull:
    passive:
      handle: [name:handle, tag:handle, name:front_face]
      default: [name:handle, name:front_face]
  rotate:
    passive:
      lid: [name:top_part, name:top_center]
      handle: [name:handle, name:top_part]
      default: [name:top_part, name:top_center]

directions:
  grasp:
    passive:
      handle: [handle_approach, down]   # from outside the handle, the hand leaning towards the body
      default: [down, front]
  lift: {active: [up], passive: [up]}
  place: {active: [up], passive: [up]}
  fit: {active: [up], passive: [up]}
  insert: {active: [stick, up], passive: [up]}
  pour: {active: [up, "towards:spout_tip"], passive: [up]}
  hammer: {active: [up], passive: [up]}
  press: {passive: [up]}
  push: {passive: [outward, front, up]}
  pull: {passive: [front]}
  rotate: {passive: [up, hinge]}

constraints:
  grasp:
    - {kind: grasp, distance: [0.0, 0.02], along: distance, angle: [0.0, 60.0]}
  lift:
    - {kind: point_to_point, distance: [0.15, 0.04], along: passive_direction, angle: [0.0, 20.0]}
  place:
    - {kind: point_to_point, distance: [-0.01, 0.025], along: passive_direction}
  fit:
    - {kind: point_to_point, distance: [0.004, 0.01], along: passive_direction, angle: [0.0, 10.0]}
  insert:
    - {kind: axis_alignment, distance: [-0.02, 0.015], along: passive_direction, angle: [0.0, 15.0],
       active_direction: from_point}
  pour:
    - {kind: point_to_point, distance: [0.04, 0.02], along: passive_direction, angle: [120.0, 12.0]}
    - {kind: point_to_point, distance: [0.05, 0.02], along: passive_direction, angle: [110.0, 12.0]}
  hammer:
    - {kind: point_to_point, distance: [-0.008, 0.004], along: passive_direction, angle: [0.0, 15.0]}
  press:
    - {kind: line_motion, distance: [0.0, 0.01], along: passive_direction}
  push:
    - {kind: hinge_arc, distance: [0.012, 0.01], along: passive_direction, needs: hinge}
    - {kind: line_motion, distance: [0.015, 0.01], along: passive_direction, needs: front}
  pull:
    - {kind: line_motion, distance: [0.0, 0.02], along: distance, needs: front}
  rotate:
    - {kind: axis_turn, distance: [0.0, 0.02], along: distance}
    - {kind: hinge_arc, distance: [0.0, 0.02], along: distance, needs: hinge}

# How an articulated stage moves once in contact, per action and motion type; the axis comes from the
# perceived geometry: down / up (the object's -z / +z), front (out of the side carrying the handle), back
# (into it), the hinge line. Travel rules: value (m or degrees), front_depth (a factor of the body's depth
# along its front), protrusion (how far a part sticks out of the body's front, plus ``add``), handle_reach (how
# far the handle stands out of the body's front, less a bar handle's own standoff of about 3.5 cm; with
# ``open_depth: true`` at least as far as an open part seen behind the front reaches, a drawer's inside seen
# from above, plus ``open_add``: the push starts 1.5 cm short of the handle and the drawer must reach its stop, so
# it goes on a little past it), hinge_close (the part's opening angle, back to closed), hinge_open (``value``
# degrees further open).
motions:
  press: {line: {axis: down, travel: {rule: value, value: 0.009}}}
  push:
    line: {axis: back, travel: {rule: handle_reach, standoff: 0.035, min: 0.02, open_depth: true, open_add: 0.035}}
    hinge: {travel: {rule: hinge_close}}
  pull: {line: {axis: front, travel: {rule: front_depth, factor: 0.5}}}
  rotate:
    turn: {axis: up, travel: {rule: value, value: 150.0}}
    hinge: {travel: {rule: hinge_open, value: 60.0}}

# The gripper's contact point per action: tcp (between the pads) or fingertip (the closed pads' lower edge,
# what presses a button or pushes a lid), and where the free rotation of a placement goes: upright (keep
# the active object's up axis up) or point_low (tip it so that its interaction point is lowest: a spout).
gripper_contact: {press: fingertip, push: fingertip}
placement: {pour: point_low}
