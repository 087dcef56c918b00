# Object vocabulary of the rules reasoner: nouns, synonyms, and what segment should measure for them.
# The simulator's objects are procedural (TASKS.md): sizes are those objects' (sim/tasks), widened for
# the +-15 % scale randomisation and for partial single-view clouds. Ranges are soft: matching cost
# grows with the log-ratio outside a range (see matching.py), so a slightly small cup still matches.
# extents: [long, short, height] in metres (segment: gravity-aligned principal axes, then height).
# aspect: height / largest horizontal extent. open_top: null = either.
# grasp_part: the part a grasp stage acts on by default. articulation: how the object opens.
version: 1

colours:          # colour name segment reports -> words an instruction may use for it
  red: [red, crimson, scarlet]
  green: [green]
  blue: [blue, navy]
  yellow: [yellow, golden]
  orange: [orange]
  purple: [purple, violet]
  brown: [brown, wooden]
  grey: [grey, gray, silver, metal]
  dark: [black, dark]
  white: [white]
  teal: [teal, cyan, turquoise]
  pink: [pink]

substances:       # "pour tea into ..." names the content: the container holding it (noun keys, best first)
  tea: [teapot]
  water: [teapot, bottle, cup]
  coffee: [teapot, cup]

nouns:
  teapot:
    synonyms: [teapot, tea pot, pot, kettle]
    extents: {long: [0.14, 0.32], short: [0.08, 0.20], height: [0.08, 0.22]}
    aspect: [0.3, 1.2]
    open_top: null          # with its lid (pour) or without (fit the lid)
    grasp_part: handle
  cup:
    synonyms: [cup, mug, teacup]
    extents: {long: [0.05, 0.12], short: [0.045, 0.11], height: [0.05, 0.12]}
    aspect: [0.5, 1.9]       # the pour_tea cup is wide: 9 cm across, 6 cm tall
    open_top: true
    grasp_part: null
  dish:
    synonyms: [dish, plate, saucer]
    extents: {long: [0.12, 0.24], short: [0.11, 0.24], height: [0.006, 0.035]}
    aspect: [0.02, 0.25]
    open_top: false
  flower:
    synonyms: [flower, rose, tulip]
    extents: {long: [0.10, 0.32], short: [0.02, 0.09], height: [0.015, 0.09]}
    aspect: [0.05, 0.6]
    open_top: false
    grasp_part: stem
  vase:
    synonyms: [vase]
    extents: {long: [0.06, 0.15], short: [0.06, 0.15], height: [0.12, 0.32]}
    aspect: [1.1, 4.0]
    open_top: true
  pen:
    synonyms: [pen, pencil, marker]
    extents: {long: [0.10, 0.19], short: [0.007, 0.03], height: [0.007, 0.03]}
    aspect: [0.04, 0.3]
    open_top: false
    grasp_part: null
  holder:
    synonyms: [pen holder, pencil holder, holder, pen cup]
    extents: {long: [0.03, 0.11], short: [0.03, 0.11], height: [0.06, 0.15]}
    aspect: [0.8, 3.0]       # the suite's holder is slim: 3.5 cm across, 8 cm tall
    open_top: true
  battery:
    synonyms: [battery, cell]
    extents: {long: [0.03, 0.08], short: [0.01, 0.03], height: [0.01, 0.08]}
    aspect: [0.15, 2.5]
    open_top: false
    grasp_part: null
  recycling bin:
    synonyms: [recycling bin, recycle bin, bin, trash can, trash bin, basket]
    extents: {long: [0.12, 0.32], short: [0.10, 0.32], height: [0.08, 0.30]}
    aspect: [0.35, 1.8]
    open_top: true
  lid:
    synonyms: [lid, teapot lid, cap, cover]
    extents: {long: [0.05, 0.13], short: [0.05, 0.13], height: [0.012, 0.06]}
    aspect: [0.1, 0.8]
    open_top: false
    grasp_part: knob
  drawer:
    synonyms: [drawer, cabinet, chest of drawers]
    extents: {long: [0.18, 0.50], short: [0.14, 0.45], height: [0.08, 0.40]}
    aspect: [0.2, 1.5]
    open_top: false
    grasp_part: handle
    articulation: prismatic
  hammer:
    synonyms: [hammer, mallet]
    extents: {long: [0.14, 0.36], short: [0.035, 0.13], height: [0.015, 0.06]}
    aspect: [0.04, 0.4]
    open_top: false
    grasp_part: handle
  button:
    synonyms: [button, switch, buzzer]
    extents: {long: [0.035, 0.13], short: [0.035, 0.13], height: [0.015, 0.08]}
    aspect: [0.12, 0.85]     # squat (base and cap): a ball of the same width is not a button
    open_top: false
    grasp_part: top          # pressed from above
  laptop:
    synonyms: [laptop, notebook, computer]
    extents: {long: [0.20, 0.42], short: [0.12, 0.32], height: [0.10, 0.32]}
    aspect: [0.3, 1.4]
    open_top: false
    grasp_part: lid
    articulation: hinge
  jar:
    synonyms: [jar, container, tin]
    extents: {long: [0.06, 0.14], short: [0.06, 0.14], height: [0.07, 0.19]}
    aspect: [0.6, 2.4]
    open_top: false
    grasp_part: lid
    articulation: screw
  # distractors the suite scatters (TASKS.md); named so they can be picked too
  block:
    synonyms: [block, cube, brick]
    extents: {long: [0.03, 0.07], short: [0.025, 0.06], height: [0.03, 0.07]}
    aspect: [0.6, 1.6]
    open_top: false
  can:
    synonyms: [can, soda can]
    extents: {long: [0.045, 0.08], short: [0.045, 0.08], height: [0.07, 0.13]}
    aspect: [1.0, 2.5]
    open_top: false
  ball:
    synonyms: [ball, sphere]
    extents: {long: [0.04, 0.07], short: [0.04, 0.07], height: [0.04, 0.07]}
    aspect: [0.8, 1.25]
    open_top: false
  bottle:
    synonyms: [bottle]
    extents: {long: [0.04, 0.07], short: [0.04, 0.07], height: [0.12, 0.20]}
    aspect: [1.8, 4.5]
    open_top: false
  bowl:
    synonyms: [bowl]
    extents: {long: [0.08, 0.14], short: [0.08, 0.14], height: [0.03, 0.06]}
    aspect: [0.2, 0.6]
    open_top: true
