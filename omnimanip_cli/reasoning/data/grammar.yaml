# Task grammar of the rules reasoner (the parser in reasoning/rules/parse.py is small; this is what it knows).
#
# An instruction is lower-cased, punctuation dropped ("can't" -> "can t"), then polite openings
# (prefixes) and closings (suffixes) and filler words are dropped and the rewrites applied in order.
# Then the task patterns are tried in order, first match wins. Pattern syntax:
#   word, a|b|c        a word, or one of several (an underscore joins words: out_of)
#   [word], [a|b]      an optional word
#   <class>            one of the verb phrases of that class (verbs: below)
#   {slot}             a noun phrase: [colour|modifier]* noun, a compound, a substance, or X <relation> Y
#   {part}             a part word (parts: below); {location}: a place noun (objects.yaml location: true)
#   {slot:noun_key}    a noun phrase that must name that noun (underscores for spaces)
# Stage templates name slots with $slot; active null = the robot's gripper. Actions are the artifact
# contract's (grasp, lift, place, fit, insert, pour, press, hammer, push, pull, rotate). $grasp_part is
# the instruction's part word, else the grasp part of the stage's passive object (objects.yaml).
# implied: objects a task needs that the instruction does not name (recycle -> the recycling bin).
# by_articulation: stages chosen by the object's articulation; a pattern whose object does not open
# that way is passed over (take the lid off the teapot is a pick-up, off the jar an opening).
# relations: slot -> [relation, anchor slot], a match cost term between the two instances.
version: 1
max_match_cost: 2.0   # a noun whose best instance costs more is "not in the scene"

fillers: [the, a, an, please, some, this, its, their, my, your, our, then, carefully, gently, slowly, now,
          quickly, just, kindly, softly, firmly, properly, again, also]
prefixes: [please, can you, could you, would you, will you, can you please, could you please, would you please,
           i want you to, i would like you to, i d like you to, i need you to, you need to, you should,
           go ahead and, try to, let s, lets, robot, hey robot, hey, ok, okay, now, first, next, then,
           be careful and, make sure to, be sure to, i want to, help me, time to]
suffixes: [please, for me, now, carefully, gently, slowly, quickly, right now, if you can, thanks, thank you,
           with your gripper, using your gripper, with the gripper, using the gripper, with your hand,
           with the robot, all the way, completely, fully, a bit, a little, thoroughly, when you are ready]

rewrites:
  # "use the hammer to press the button" -> "press the button with the hammer"
  - {pattern: '^use (?P<tool>.+?) to (?P<rest>.+)$', replace: '\g<rest> with \g<tool>'}
  - {pattern: '^(?:take|grab|pick up|get) (?P<tool>.+?) and (?P<rest>.+?) with it$', replace: '\g<rest> with \g<tool>'}
  # "the cup that is on the dish" -> "the cup on the dish"
  - {pattern: '(?P<x>\w+) (?:that|which) (?:is|are|s|sits|stands|lies|rests) (?P<p>on|in|inside|under|beside|near|next to|on top of) ', replace: '\g<x> \g<p> '}
  # "the button that is red" -> "red button"
  - {pattern: '(?P<x>\w+) (?:that|which) (?:is|are|s|looks) (?P<c>\w+)\b', replace: '\g<c> \g<x>'}
  - {pattern: '\b(?:on top of|atop)\b', replace: 'on'}
  # "the cup sitting on the dish" -> "the cup on the dish"
  - {pattern: '\b(?:sitting|standing|resting|lying|placed|located|kept) (?P<p>on|in|inside)\b', replace: '\g<p>'}
  # "pour the tea from the teapot into the cup": the content named beside its container
  - {pattern: '^(?P<v>pour|tip|empty|serve|decant) (?:some )?(?:tea|water|coffee|milk|juice|wine) from ', replace: '\g<v> from '}

verbs:
  pour: [pour, pour out, empty, tip, decant, serve, tilt, dispense]
  insert: [insert, put, place, stick, slide, push, drop, set, plant, slot, plug, poke, stuff, lower, dip, dunk,
           shoot, throw, toss, sink, move, get, stand, arrange]
  put: [put, place, set, lay, drop, move, bring, transfer, carry, get, position, leave, deliver, take, relocate]
  fit: [fit, put, place, set, lay, pop, seat, mount, screw, return, move]
  pick: [pick up, lift up, lift, raise, grab, grasp, take, get, pick, hold up, remove, collect, fetch, hoist]
  open: [open, open up, pull open, slide open, swing open, twist open, flip open, lift open, unscrew, unseal,
         unlock, unlid]
  close: [close, close up, shut, push closed, slide closed, swing shut, slam, seal, fold down, fold shut]
  press: [press, push, push down, press down, hit, tap, click, depress, punch, poke, activate, trigger, smash,
          bop, jab, mash, ring]
  hammer: [hammer, hit, strike, bang, pound, whack, knock, smash, bash, tap, beat, smack, drive, nail]
  recycle: [recycle, throw away, throw out, discard, dispose of, trash, chuck, toss, get rid of, bin, junk,
            throw, put away]
  slide: [push, slide, shove, nudge, roll, scoot, drag, move]
  takeoff: [take, remove, lift, pull, twist, unscrew, pop, get, take off, unscrew off]

relations:   # inside a noun phrase: "the cup on the dish", "the pen next to the bowl"
  "on": ["on", on top of, sitting on, standing on, resting on, lying on, from]
  in: [in, inside]
  under: [under, beneath, below, underneath]
  near: [near, next to, beside, by]

modifiers: [small, big, large, little, tiny, huge, tall, short, long, empty, full, left, right, front, back, near,
            far, other, only, closed, open, opened, round, square, flat, old, new, clean, dirty, plastic, glass,
            ceramic, paper, toy, kitchen, single, lone, whole, entire, upper, lower, top, bottom, same, nearest,
            closest, shiny, light, heavy, cardboard, rubber, fresh]
stop_words: [to, into, onto, with, using, and, from, "off", out, of, up, down, away, under, "on", in, at, it, is, are,
             by, for, over, then, that, which, open, close, shut]

tasks:
  - id: pour
    patterns: ["<pour> {active} into|in|onto|over {passive}", "<pour> from {active} into|in {passive}",
               "<pour> [some] {active} out into|in {passive}",
               "fill [up] {passive} with|using|from {active}", "fill {passive} up with {active}",
               "<pour> {passive} [a] cup of {active}"]
    stages:
      - {action: grasp, active: null, passive: $active, part: $grasp_part}
      - {action: pour, active: $active, passive: $passive, part: null}

  # a place, not an object: "put the puck on the target" (objects.yaml location: true)
  - id: place_at
    patterns: ["<put> {active} on|onto|at|to|in|into|inside|over|toward|towards {location}",
               "<pick> {active} and <put> it on|onto|at|to|in|into {location}",
               "<pick> {active} [up] and drop|place|put|set it at|on|onto|to|in {location}",
               "<put> {active} down on|at {location}", "<put> down {active} on|at {location}",
               "bring|move|carry|take|get {active} over to {location}"]
    stages:
      - {action: grasp, active: null, passive: $active, part: $grasp_part}
      - {action: place, active: $active, passive: null, part: null, location: $location}

  # moved along the table, not carried: "push the mug under the coffee machine". A robot pushes a mug
  # it is asked to push (Meta-World's coffee-push slides it): one push stage with the mug as the object
  # that moves and the machine as where it goes; lifting it there would be a place, not a push.
  - id: push_to
    patterns: ["<slide> {active} under|beneath|below|underneath|to|toward|towards|beside|against|next_to|up_to|in_front_of|behind {passive}",
               "<slide> {active} over to|under {passive}", "<slide> {active} all the way to {passive}"]
    stages:
      - {action: push, active: $active, passive: $passive, part: null}

  # pushed to a place: "slide the puck to the goal"
  - id: push_to_place
    patterns: ["<slide> {active} to|toward|towards|onto|into|over_to|up_to|on {location}"]
    stages:
      - {action: push, active: $active, passive: null, part: null, location: $location}

  # carried and set down beside or under another object: "put the cup under the coffee machine"
  - id: place_by
    patterns: ["<put> {active} under|beneath|below|underneath|beside|next_to|near|behind|in_front_of|by {passive}",
               "<pick> {active} and <put> it under|beneath|beside|next_to|near|behind|in_front_of {passive}"]
    stages:
      - {action: grasp, active: null, passive: $active, part: $grasp_part}
      - {action: place, active: $active, passive: $passive, part: null}

  - id: recycle
    patterns: ["recycle {active}", "<recycle> {active}", "<recycle> {active} in|into {passive:recycling_bin}",
               "<put> {active} in|into|inside {passive:recycling_bin}", "<pick> {active} and <put> it in|into {passive:recycling_bin}",
               "<insert> {active} in|into {passive:recycling_bin}", "<recycle> away {active}",
               "<recycle> {active} away|out"]
    implied: {passive: recycling bin}
    stages:
      - {action: grasp, active: null, passive: $active, part: $grasp_part}
      - {action: place, active: $active, passive: $passive, part: null}

  - id: insert
    patterns: ["<insert> {active} into|in|inside|through {passive}", "<insert> {active} down into {passive}",
               "<pick> {active} [up] and <insert> it into|in|inside {passive}",
               "<insert> {active} [back] into|in {passive}", "<put> {active} back in|into {passive}",
               "<pick> {active} up and put it in|into {passive}"]
    stages:
      - {action: grasp, active: null, passive: $active, part: $grasp_part}
      - {action: insert, active: $active, passive: $passive, part: null}

  - id: hammer
    patterns: ["<hammer> {passive} with|using {active:hammer}", "<press> {passive} with|using {active:hammer}",
               "<hammer> {passive} down with|using {active:hammer}", "<hammer> down {passive} with {active:hammer}",
               "<pick> {active:hammer} and <hammer> {passive} [with it]", "<hammer> {passive} with|using {active}",
               "hammer {passive}", "hammer {passive} down|in", "hammer in|down {passive}",
               "<hammer> {passive} in with {active:hammer}"]
    implied: {active: hammer}
    stages:
      - {action: grasp, active: null, passive: $active, part: $grasp_part}
      - {action: hammer, active: $active, passive: $passive, part: null}

  - id: open
    patterns: ["<open> {part} of {object}", "<open> {object} {part}", "<takeoff> {part} off|from|of {object}",
               "<takeoff> off {part} of {object}", "<takeoff> {part} off of {object}", "remove {part} of {object}",
               "<takeoff> {object} {part} off", "pull {object} open|out", "pull out {object}", "pull open {object}",
               "slide {object} out|open", "slide out {object}", "slide open {object}", "draw out {object}",
               "draw {object} out|open", "swing {object} open", "swing open {object}", "twist {object} open|off",
               "twist open {object}", "flip {object} open", "flip open {object}", "lift {part} of {object}",
               "raise {part} of {object}", "pull {part} of {object} out|open", "pull out {part} of {object}",
               "<open> {object}", "<open> {object} up", "unscrew {part} from|of {object}", "lift {object} open",
               "slide {part} of {object} out|open"]
    by_articulation:
      prismatic:   # a drawer slides out, a window slides open: grasp its handle, pull along the slide
        - {action: grasp, active: null, passive: $object, part: $grasp_part}
        - {action: pull, active: null, passive: $object, part: $grasp_part}
      hinge:       # a door swings about its hinge: grasp its handle, rotate
        - {action: grasp, active: null, passive: $object, part: $grasp_part}
        - {action: rotate, active: null, passive: $object, part: $grasp_part}
      screw:
        - {action: grasp, active: null, passive: $object, part: $grasp_part}
        - {action: rotate, active: null, passive: $object, part: $grasp_part}

  - id: fit
    patterns: ["<fit> {active} onto|on|over|atop {passive}", "<fit> {active} back on|onto {passive}",
               "cover {passive} with|using {active}", "close|cap|seal|top {passive} with|using {active}",
               "<pick> {active} [up] and <fit> it on|onto|over {passive}", "<fit> {active} on top on {passive}",
               "<fit> {active} down on|onto {passive}", "<fit> down {active} on|onto {passive}"]
    stages:
      - {action: grasp, active: null, passive: $active, part: $grasp_part}
      - {action: fit, active: $active, passive: $passive, part: null}

  - id: close
    patterns: ["<close> {part} of {object}", "<close> {object} {part}", "push in {object}", "push {object} in|closed|shut|back_in",
               "slide {object} in|closed|shut|back_in", "slide in {object}", "fold {part} of {object} down|shut|closed",
               "fold down {part} of {object}", "fold {object} down|shut|closed", "fold down {object}",
               "push {part} of {object} down|closed|shut", "push down {part} of {object}", "lower {part} of {object}",
               "swing {object} shut|closed", "put {part} of {object} down", "put down {part} of {object}",
               "flip {part} of {object} down|shut|closed", "<close> {object}", "<close> {object} up"]
    by_articulation:
      # closing pushes the part home; no grasp needed (as the simulated oracles do it)
      prismatic:
        - {action: push, active: null, passive: $object, part: $grasp_part}
      hinge:
        - {action: push, active: null, passive: $object, part: $grasp_part}
      screw:
        - {action: grasp, active: null, passive: $object, part: $grasp_part}
        - {action: rotate, active: null, passive: $object, part: $grasp_part}

  # turned about its axis: "turn the dial", "turn the faucet on"; what does not turn (a lamp) is pressed
  - id: turn
    patterns: ["turn|rotate|twist|spin {object}", "turn|rotate|twist|spin {object} on|off|left|right|clockwise|anticlockwise|counterclockwise|around",
               "turn|rotate|twist on|off {object}", "turn|rotate|twist {part} of {object}",
               "pull|push|flip|lift|raise|lower {object} up|down", "pull|flip|lift|raise|lower {object}",
               "pull|push|flip {part} of {object} up|down"]
    by_articulation:
      hinge:
        - {action: grasp, active: null, passive: $object, part: $grasp_part}
        - {action: rotate, active: null, passive: $object, part: $grasp_part}
      screw:
        - {action: grasp, active: null, passive: $object, part: $grasp_part}
        - {action: rotate, active: null, passive: $object, part: $grasp_part}
      prismatic:
        - {action: grasp, active: null, passive: $object, part: $grasp_part}
        - {action: pull, active: null, passive: $object, part: $grasp_part}

  - id: pick_up
    patterns: ["pick up {object} on|from|off {support}", "pick {object} up from|off {support}",
               "<pick> {object} off|from|out_of|off_of {support}", "<pick> {object} up from|off|out_of {support}",
               "lift {object} off {support}", "lift {object} from {support}",
               "pick up {object}", "pick {object} up", "<pick> {object} up", "<pick> {object} into the air",
               "<pick> {object}", "hold {object} up", "take hold of {object}", "raise {object} up"]
    relations: {object: ["on", support]}   # the object stands on the support: disambiguates among cups
    stages:
      - {action: grasp, active: null, passive: $object, part: $grasp_part}
      - {action: lift, active: $object, passive: $support, part: null}

  - id: press
    patterns: ["<press> {object}", "<press> {object} down|in", "<press> down|in on {object}", "<press> on {object}",
               "<press> down {object}", "push down on {object}", "press down on {object}", "give {object} a press|push|tap",
               "turn on {object}", "switch on {object}"]
    stages:
      - {action: press, active: null, passive: $object, part: $grasp_part}

parts: [handle, lid, knob, spout, stem, cap, top, door, drawer, opening, rim, head, button, lever, dial, hinge,
        window, screen, edge, front, base, tap, faucet handle, cover, front door]
