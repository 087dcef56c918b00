# Object vocabulary of the rules reasoner: nouns, synonyms, and what segment should measure for them.
# Ranges are what the geometric segmenter measures on the simulated suite (sim/tasks; seeds 100-109,
# 45 deg, checked at 0 and 90 deg), widened by about 10 %: partial single-view clouds, not the objects'
# true sizes (a recycling bin's far wall is lost: 9 cm tall; a cabinet with its drawer out is 55 cm
# long). Ranges are soft: matching cost grows with the log-ratio outside a range (see matching.py), and
# an instance another noun fits clearly better is explained away, so the suite's distractors (block,
# can, ball, bottle, bowl) are nouns here too.
# extents: [long, short, height] in metres (segment: gravity-aligned principal axes, then height).
# aspect: height / largest horizontal extent. open_top: null = either (segment's cavity test is noisy
# on irregular objects: the gap under a laptop lid, a hammer's head, a dish's rim, an open drawer).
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
    extents: {long: [0.14, 0.25], short: [0.06, 0.14], height: [0.10, 0.17]}
    aspect: [0.5, 1.0]
    open_top: null
    grasp_part: handle
  cup:
    synonyms: [cup, mug, teacup]
    extents: {long: [0.055, 0.13], short: [0.045, 0.13], height: [0.05, 0.115]}
    aspect: [0.55, 1.75]     # the pour_tea cup is wide (10 x 6.5 cm), the mug tall (8 x 9 cm)
    open_top: true
    grasp_part: null
  dish:
    synonyms: [dish, plate, saucer]
    extents: {long: [0.12, 0.21], short: [0.11, 0.21], height: [0.012, 0.045]}
    aspect: [0.08, 0.28]
    open_top: null
  flower:
    synonyms: [flower, rose, tulip]
    extents: {long: [0.15, 0.31], short: [0.006, 0.05], height: [0.015, 0.05]}  # 8 mm: the stem alone
    aspect: [0.08, 0.2]
    open_top: null
    grasp_part: stem
  vase:
    synonyms: [vase]
    extents: {long: [0.05, 0.085], short: [0.045, 0.085], height: [0.095, 0.155]}
    aspect: [1.7, 2.3]
    open_top: true
  pen:
    synonyms: [pen, pencil, marker]
    extents: {long: [0.11, 0.19], short: [0.008, 0.03], height: [0.008, 0.03]}
    aspect: [0.05, 0.2]
    open_top: false
    grasp_part: null
  holder:
    synonyms: [pen holder, pencil holder, holder, pen cup]
    extents: {long: [0.03, 0.055], short: [0.028, 0.055], height: [0.065, 0.11]}
    aspect: [1.8, 2.9]
    open_top: true
  battery:
    synonyms: [battery, cell]
    extents: {long: [0.04, 0.07], short: [0.018, 0.036], height: [0.012, 0.03]}
    aspect: [0.22, 0.6]
    open_top: false
    grasp_part: null
  recycling bin:
    synonyms: [recycling bin, recycle bin, bin, trash can, trash bin, basket]
    extents: {long: [0.13, 0.23], short: [0.09, 0.20], height: [0.07, 0.115]}
    aspect: [0.38, 0.62]
    open_top: true
  lid:
    synonyms: [lid, teapot lid, cap, cover]
    extents: {long: [0.065, 0.11], short: [0.055, 0.11], height: [0.012, 0.05]}
    aspect: [0.14, 0.6]
    open_top: false
    grasp_part: knob
  drawer:
    synonyms: [drawer, cabinet, chest of drawers]
    extents: {long: [0.28, 0.62], short: [0.22, 0.36], height: [0.16, 0.26]}  # closed 32-39, drawer out 46-57
    aspect: [0.34, 0.8]
    open_top: null
    grasp_part: handle
    articulation: prismatic
  hammer:
    synonyms: [hammer, mallet]
    extents: {long: [0.11, 0.30], short: [0.015, 0.12], height: [0.013, 0.04]}  # 2 cm: the handle alone
    aspect: [0.07, 0.2]
    open_top: null
    grasp_part: handle
  button:
    synonyms: [button, switch, buzzer]
    extents: {long: [0.06, 0.10], short: [0.055, 0.10], height: [0.045, 0.075]}
    aspect: [0.65, 0.88]     # squat (base and cap): a ball or block of the same width is not a button
    open_top: false
    grasp_part: top          # pressed from above
  laptop:
    synonyms: [laptop, notebook, computer]
    extents: {long: [0.24, 0.42], short: [0.17, 0.38], height: [0.17, 0.29]}
    aspect: [0.55, 0.85]
    open_top: null
    grasp_part: lid
    articulation: hinge
  jar:
    synonyms: [jar, container, tin]
    extents: {long: [0.07, 0.115], short: [0.065, 0.115], height: [0.12, 0.18]}
    aspect: [1.4, 1.9]
    open_top: false
    grasp_part: lid
    articulation: screw
  # distractors the suite scatters (TASKS.md); named so they can be picked too
  block:
    synonyms: [block, cube, brick]
    extents: {long: [0.04, 0.07], short: [0.03, 0.06], height: [0.04, 0.065]}
    aspect: [0.75, 1.15]
    open_top: false
  can:
    synonyms: [can, soda can]
    extents: {long: [0.045, 0.075], short: [0.045, 0.075], height: [0.08, 0.125]}
    aspect: [1.5, 1.95]
    open_top: false
  ball:
    synonyms: [ball, sphere]
    extents: {long: [0.04, 0.07], short: [0.04, 0.07], height: [0.045, 0.07]}
    aspect: [0.95, 1.45]
    open_top: false
  bottle:
    synonyms: [bottle]
    extents: {long: [0.04, 0.065], short: [0.035, 0.065], height: [0.11, 0.20]}
    aspect: [2.4, 3.8]
    open_top: false
  bowl:
    synonyms: [bowl]
    extents: {long: [0.08, 0.13], short: [0.075, 0.13], height: [0.03, 0.05]}
    aspect: [0.33, 0.48]
    open_top: true
