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

# Beyond the suite's measured nouns (rival: true, ranges measured on the suite), the vocabulary holds
# tabletop, kitchen, office, workshop, toy and furniture objects and parts with real-size priors (soft),
# colour priors where they hold (colours:), parts matched to the instance that carries them (part:) and
# places (location: a target or goal, a marker when the scene shows one).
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

compounds:        # a compound that names an object's part ("the laptop lid": the laptop, its lid)
  laptop lid: {noun: laptop, part: lid}
  laptop screen: {noun: laptop, part: lid}
  jar lid: {noun: jar, part: lid}
  jar cap: {noun: jar, part: lid}
  jar top: {noun: jar, part: lid}
  spice jar: {noun: jar}
  jam jar: {noun: jar}
  honey jar: {noun: jar}
  cookie tin: {noun: jar}
  cabinet drawer: {noun: drawer}
  desk drawer: {noun: drawer}
  dresser drawer: {noun: drawer}
  drawer front: {noun: drawer, part: handle}
  coffee cup: {noun: cup}
  coffee mug: {noun: cup}
  tea cup: {noun: cup}
  tea mug: {noun: cup}
  water glass: {noun: glass}
  water bottle: {noun: bottle}
  soda bottle: {noun: bottle}
  plastic bottle: {noun: bottle}
  beer can: {noun: can}
  coke can: {noun: can}
  tin can: {noun: can}
  pencil cup: {noun: holder}
  pen pot: {noun: holder}
  flower vase: {noun: vase}
  window handle: {noun: window, part: handle}
  door handle bar: {noun: door, part: handle}
  box lid: {noun: lid}
  teapot handle: {noun: teapot, part: handle}
  hammer handle: {noun: hammer, part: handle}
  flower stem: {noun: flower, part: stem}
  recycling basket: {noun: recycling bin}
  waste bin: {noun: recycling bin}
  waste basket: {noun: recycling bin}
  wastepaper basket: {noun: recycling bin}
  garbage can: {noun: recycling bin}
  garbage bin: {noun: recycling bin}
  rubbish bin: {noun: recycling bin}
  coffee machine button: {noun: coffee machine, part: button}

substances:       # "pour tea into ..." names the content: the container holding it (noun keys, best first)
  tea: [teapot]
  water: [teapot, bottle, cup]
  coffee: [teapot, cup]
  milk: [jug, bottle, cup]
  juice: [jug, bottle, carton]
  wine: [wine bottle, bottle]

nouns:
  teapot:
    rival: true
    synonyms: [teapot, tea pot, pot, kettle]
    extents: {long: [0.14, 0.25], short: [0.06, 0.14], height: [0.10, 0.17]}
    aspect: [0.5, 1.0]
    open_top: null
    grasp_part: handle
  cup:
    rival: true
    synonyms: [cup, mug, teacup]
    extents: {long: [0.055, 0.13], short: [0.045, 0.13], height: [0.05, 0.115]}
    aspect: [0.55, 1.75]     # the pour_tea cup is wide (10 x 6.5 cm), the mug tall (8 x 9 cm)
    open_top: true
    grasp_part: null
  dish:
    rival: true
    synonyms: [dish, plate, saucer]
    extents: {long: [0.12, 0.21], short: [0.11, 0.21], height: [0.012, 0.045]}
    aspect: [0.08, 0.28]
    open_top: null
  flower:
    rival: true
    synonyms: [flower, rose, tulip]
    extents: {long: [0.15, 0.31], short: [0.006, 0.05], height: [0.015, 0.05]}  # 8 mm: the stem alone
    aspect: [0.08, 0.2]
    open_top: null
    grasp_part: stem
  vase:
    rival: true
    synonyms: [vase]
    extents: {long: [0.05, 0.085], short: [0.045, 0.085], height: [0.095, 0.155]}
    aspect: [1.7, 2.3]
    open_top: true
  pen:
    rival: true
    synonyms: [pen, pencil, marker]
    extents: {long: [0.11, 0.19], short: [0.008, 0.03], height: [0.008, 0.03]}
    aspect: [0.05, 0.2]
    open_top: false
    grasp_part: null
  holder:
    rival: true
    synonyms: [pen holder, pencil holder, holder, pen cup]
    extents: {long: [0.03, 0.055], short: [0.028, 0.055], height: [0.065, 0.11]}
    aspect: [1.8, 2.9]
    open_top: true
  battery:
    rival: true
    synonyms: [battery, cell]
    extents: {long: [0.04, 0.07], short: [0.018, 0.036], height: [0.012, 0.03]}
    aspect: [0.22, 0.6]
    open_top: false
    grasp_part: null
  recycling bin:
    rival: true
    synonyms: [recycling bin, recycle bin, bin, trash can, trash bin, basket]
    extents: {long: [0.13, 0.23], short: [0.09, 0.20], height: [0.07, 0.115]}
    aspect: [0.38, 0.62]
    open_top: true
  lid:
    rival: true
    part: true
    synonyms: [lid, teapot lid, cap, cover]
    extents: {long: [0.065, 0.11], short: [0.055, 0.11], height: [0.012, 0.05]}
    aspect: [0.14, 0.6]
    open_top: false
    grasp_part: knob
  drawer:
    rival: true
    part: true
    synonyms: [drawer, cabinet, chest of drawers]
    extents: {long: [0.28, 0.62], short: [0.22, 0.36], height: [0.16, 0.26]}  # closed 32-39, drawer out 46-57
    aspect: [0.34, 0.8]
    open_top: null
    grasp_part: handle
    articulation: prismatic
  hammer:
    rival: true
    synonyms: [hammer, mallet]
    extents: {long: [0.11, 0.30], short: [0.015, 0.12], height: [0.013, 0.04]}  # 2 cm: the handle alone
    aspect: [0.07, 0.2]
    open_top: null
    grasp_part: handle
  button:
    rival: true
    part: true
    synonyms: [button, switch, buzzer]
    extents: {long: [0.06, 0.10], short: [0.055, 0.10], height: [0.045, 0.075]}
    aspect: [0.65, 0.88]     # squat (base and cap): a ball or block of the same width is not a button
    open_top: false
    grasp_part: top          # pressed from above
  laptop:
    rival: true
    synonyms: [laptop, notebook, computer]
    extents: {long: [0.24, 0.42], short: [0.17, 0.38], height: [0.17, 0.29]}
    aspect: [0.55, 0.85]
    open_top: null
    grasp_part: lid
    articulation: hinge
  jar:
    rival: true
    synonyms: [jar, container, tin]
    extents: {long: [0.07, 0.115], short: [0.065, 0.115], height: [0.12, 0.18]}
    aspect: [1.4, 1.9]
    open_top: false
    grasp_part: lid
    articulation: screw
  # distractors the suite scatters (TASKS.md); named so they can be picked too
  block:
    rival: true
    synonyms: [block, cube, brick]
    extents: {long: [0.04, 0.07], short: [0.03, 0.06], height: [0.04, 0.065]}
    aspect: [0.75, 1.15]
    open_top: false
  can:
    rival: true
    synonyms: [can, soda can]
    extents: {long: [0.045, 0.075], short: [0.045, 0.075], height: [0.08, 0.125]}
    aspect: [1.5, 1.95]
    open_top: false
  ball:
    rival: true
    synonyms: [ball, sphere]
    extents: {long: [0.04, 0.07], short: [0.04, 0.07], height: [0.045, 0.07]}
    aspect: [0.95, 1.45]
    open_top: false
  bottle:
    rival: true
    synonyms: [bottle]
    extents: {long: [0.04, 0.065], short: [0.035, 0.065], height: [0.11, 0.20]}
    aspect: [2.4, 3.8]
    open_top: false
  bowl:
    rival: true
    synonyms: [bowl]
    extents: {long: [0.08, 0.13], short: [0.075, 0.13], height: [0.03, 0.05]}
    aspect: [0.33, 0.48]
    open_top: true
  # ---- the wider vocabulary: tabletop, kitchen, office, workshop, toys, furniture and their parts, places.
  # Size priors are real sizes, widened (soft: a cost beyond them, none inside); no rival: only the
  # measured nouns above explain an instance away. part: may be matched to the larger instance that
  # carries it. location: a place (a marker when one is seen), never an object to grasp.
  glass: {extents: {height: [0.06, 0.25], long: [0.04, 0.12], short: [0.04, 0.12]}, open_top: true, synonyms: [glass, drinking glass, tumbler, wine glass, beaker]}
  thermos: {extents: {height: [0.12, 0.35], long: [0.05, 0.12], short: [0.05, 0.12]}, synonyms: [thermos, flask, vacuum flask, travel mug, tumbler bottle]}
  jug: {extents: {height: [0.1, 0.35], long: [0.08, 0.25], short: [0.06, 0.2]}, synonyms: [jug, pitcher, carafe, decanter, creamer]}
  pan: {extents: {height: [0.03, 0.2], long: [0.15, 0.6], short: [0.12, 0.35]}, grasp_part: handle, synonyms: [pan, frying pan, skillet, saucepan, wok, pot lid handle pan]}
  cooking pot: {extents: {height: [0.08, 0.35], long: [0.15, 0.4], short: [0.15, 0.4]}, open_top: true, synonyms: [cooking pot, stock pot, casserole, dutch oven]}
  spoon: {extents: {height: [0.005, 0.06], long: [0.1, 0.4], short: [0.01, 0.1]}, synonyms: [spoon, teaspoon, tablespoon, ladle]}
  fork: {extents: {height: [0.005, 0.03], long: [0.12, 0.25], short: [0.01, 0.04]}, synonyms: [fork]}
  knife: {extents: {height: [0.005, 0.03], long: [0.12, 0.35], short: [0.01, 0.05]}, synonyms: [knife, butter knife, kitchen knife]}
  whisk: {extents: {height: [0.02, 0.08], long: [0.15, 0.35], short: [0.03, 0.08]}, synonyms: [whisk, beater]}
  tongs: {extents: {height: [0.01, 0.05], long: [0.15, 0.4], short: [0.02, 0.06]}, synonyms: [tongs]}
  cutting board: {extents: {height: [0.005, 0.05], long: [0.2, 0.6], short: [0.12, 0.4]}, synonyms: [cutting board, chopping board, breadboard]}
  tray: {extents: {height: [0.005, 0.07], long: [0.2, 0.7], short: [0.12, 0.5]}, synonyms: [tray, baking tray, serving tray, platter, baking sheet]}
  colander: {extents: {height: [0.05, 0.2], long: [0.12, 0.35], short: [0.12, 0.35]}, open_top: true, synonyms: [colander, strainer, sieve]}
  grater: {extents: {height: [0.05, 0.3], long: [0.08, 0.3], short: [0.05, 0.15]}, synonyms: [grater]}
  toaster: {extents: {height: [0.15, 0.3], long: [0.18, 0.4], short: [0.1, 0.25]}, synonyms: [toaster]}
  microwave: {extents: {height: [0.2, 0.4], long: [0.35, 0.6], short: [0.25, 0.5]}, grasp_part: door, synonyms: [microwave, microwave oven]}
  oven: {extents: {height: [0.3, 1.0], long: [0.4, 1.0], short: [0.3, 0.8]}, grasp_part: door, synonyms: [oven, stove, cooker]}
  fridge: {extents: {height: [0.3, 2.0], long: [0.3, 1.0], short: [0.3, 0.9]}, grasp_part: door, synonyms: [fridge, refrigerator, freezer, mini fridge]}
  coffee machine: {extents: {height: [0.2, 0.55], long: [0.15, 0.55], short: [0.12, 0.5]}, grasp_part: button, synonyms: [coffee machine, coffee maker, espresso machine, coffeemaker, coffee brewer]}
  blender: {extents: {height: [0.2, 0.5], long: [0.1, 0.3], short: [0.1, 0.3]}, synonyms: [blender, mixer, food processor]}
  salt shaker: {extents: {height: [0.06, 0.2], long: [0.03, 0.08], short: [0.03, 0.08]}, synonyms: [salt shaker, pepper shaker, shaker, salt, pepper, pepper mill, grinder]}
  apple: {colours: [red, green, yellow], extents: {height: [0.05, 0.11], long: [0.05, 0.11], short: [0.05, 0.11]}, synonyms: [apple, pear, peach]}
  banana: {colours: [yellow, green, brown], extents: {height: [0.02, 0.06], long: [0.12, 0.25], short: [0.03, 0.06]}, synonyms: [banana, plantain]}
  orange: {colours: [orange], extents: {height: [0.05, 0.12], long: [0.05, 0.12], short: [0.05, 0.12]}, synonyms: [orange, tangerine, mandarin, clementine, grapefruit]}
  lemon: {colours: [yellow, green], extents: {height: [0.04, 0.08], long: [0.04, 0.1], short: [0.04, 0.08]}, synonyms: [lemon, lime]}
  tomato: {colours: [red, orange], extents: {height: [0.02, 0.09], long: [0.02, 0.1], short: [0.02, 0.1]}, synonyms: [tomato, cherry tomato]}
  potato: {colours: [brown, yellow, white, purple], extents: {height: [0.03, 0.1], long: [0.04, 0.14], short: [0.04, 0.1]}, synonyms: [potato, onion, sweet potato]}
  carrot: {extents: {height: [0.02, 0.08], long: [0.1, 0.3], short: [0.02, 0.08]}, synonyms: [carrot, cucumber, zucchini, eggplant]}
  egg: {colours: [white, brown], extents: {height: [0.035, 0.07], long: [0.04, 0.07], short: [0.035, 0.055]}, synonyms: [egg]}
  bread: {colours: [brown, white, yellow], extents: {height: [0.02, 0.15], long: [0.06, 0.4], short: [0.05, 0.15]}, synonyms: [bread, loaf, bun, roll, bagel, toast, sandwich]}
  sponge: {extents: {height: [0.01, 0.05], long: [0.06, 0.15], short: [0.04, 0.1]}, synonyms: [sponge, scrubber, scouring pad]}
  soap: {extents: {height: [0.02, 0.25], long: [0.05, 0.12], short: [0.03, 0.1]}, synonyms: [soap, soap bar, dish soap, soap bottle, soap dispenser, detergent]}
  towel: {extents: {height: [0.002, 0.08], long: [0.05, 0.8], short: [0.05, 0.6]}, synonyms: [towel, dish towel, tea towel, napkin, cloth, rag, paper towel, tissue]}
  lunch box: {extents: {height: [0.04, 0.15], long: [0.12, 0.3], short: [0.08, 0.25]}, grasp_part: lid, synonyms: [lunch box, lunchbox, food container, tupperware, bento box]}
  carton: {extents: {height: [0.08, 0.35], long: [0.05, 0.25], short: [0.04, 0.12]}, synonyms: [carton, milk carton, juice box, juice carton, cereal box]}
  straw: {extents: {height: [0.003, 0.02], long: [0.1, 0.3], short: [0.003, 0.02]}, synonyms: [straw, drinking straw, chopstick, chopsticks, skewer]}
  dish rack: {extents: {height: [0.08, 0.35], long: [0.3, 0.6], short: [0.2, 0.45]}, synonyms: [dish rack, drying rack, dish drainer]}
  faucet: {articulation: hinge, extents: {height: [0.05, 0.4], long: [0.04, 0.35], short: [0.02, 0.25]}, grasp_part: handle, part: true, synonyms: [faucet, tap, faucet handle, tap handle, spigot]}
  sink: {extents: {height: [0.1, 0.4], long: [0.3, 0.9], short: [0.25, 0.6]}, open_top: true, synonyms: [sink, basin, washbasin]}
  sugar bowl: {extents: {height: [0.05, 0.12], long: [0.07, 0.15], short: [0.07, 0.15]}, synonyms: [sugar bowl, sugar pot, butter dish]}
  wine bottle: {extents: {height: [0.15, 0.4], long: [0.05, 0.1], short: [0.05, 0.1]}, synonyms: [wine bottle, beer bottle, milk bottle, glass bottle, oil bottle, ketchup bottle]}
  corkscrew: {extents: {height: [0.01, 0.08], long: [0.06, 0.2], short: [0.01, 0.06]}, synonyms: [corkscrew, bottle opener, can opener, peeler]}
  cork: {extents: {height: [0.015, 0.06], long: [0.015, 0.05], short: [0.015, 0.05]}, synonyms: [cork, stopper, bung]}
  pot holder: {extents: {height: [0.003, 0.05], long: [0.08, 0.3], short: [0.08, 0.25]}, synonyms: [pot holder, oven mitt, oven glove, trivet, coaster]}
  highlighter: {extents: {height: [0.008, 0.03], long: [0.08, 0.16], short: [0.008, 0.03]}, synonyms: [highlighter, crayon, felt tip, chalk, paint marker]}
  eraser: {extents: {height: [0.008, 0.025], long: [0.03, 0.08], short: [0.015, 0.04]}, synonyms: [eraser, rubber eraser]}
  ruler: {extents: {height: [0.002, 0.015], long: [0.15, 1.0], short: [0.02, 0.06]}, synonyms: [ruler, straightedge, yardstick]}
  stapler: {extents: {height: [0.04, 0.1], long: [0.1, 0.25], short: [0.03, 0.08]}, synonyms: [stapler, hole punch, puncher]}
  tape: {extents: {height: [0.02, 0.08], long: [0.04, 0.15], short: [0.04, 0.12]}, synonyms: [tape, tape roll, roll of tape, duct tape, masking tape, tape dispenser]}
  scissors: {extents: {height: [0.008, 0.03], long: [0.1, 0.25], short: [0.04, 0.1]}, grasp_part: handle, synonyms: [scissors, shears, pair of scissors]}
  paper: {extents: {height: [0.0005, 0.01], long: [0.05, 0.35], short: [0.05, 0.3]}, synonyms: [paper, sheet of paper, sheet, page, letter, note, sticky note, post it, card, postcard, envelope, photo]}
  book: {extents: {height: [0.005, 0.08], long: [0.12, 0.4], short: [0.09, 0.3]}, synonyms: [book, paperback, textbook, magazine, diary, journal, binder, folder, file folder, notepad, clipboard]}
  calculator: {extents: {height: [0.008, 0.03], long: [0.1, 0.2], short: [0.06, 0.1]}, synonyms: [calculator]}
  mouse: {extents: {height: [0.025, 0.05], long: [0.08, 0.14], short: [0.05, 0.08]}, synonyms: [mouse, computer mouse]}
  keyboard: {extents: {height: [0.01, 0.05], long: [0.25, 0.5], short: [0.1, 0.2]}, synonyms: [keyboard]}
  phone: {extents: {height: [0.005, 0.02], long: [0.1, 0.18], short: [0.05, 0.09]}, synonyms: [phone, smartphone, mobile phone, cell phone, cellphone, iphone]}
  tablet: {extents: {height: [0.005, 0.02], long: [0.15, 0.35], short: [0.1, 0.25]}, synonyms: [tablet, ipad, e reader, kindle]}
  monitor: {extents: {height: [0.2, 0.8], long: [0.3, 1.0], short: [0.05, 0.3]}, synonyms: [monitor, screen, display, tv, television]}
  remote: {extents: {height: [0.01, 0.05], long: [0.1, 0.25], short: [0.03, 0.1]}, synonyms: [remote, remote control, controller, game controller, clicker]}
  usb stick: {extents: {height: [0.003, 0.015], long: [0.02, 0.08], short: [0.01, 0.03]}, synonyms: [usb stick, usb drive, flash drive, memory stick, dongle, sd card]}
  headphones: {extents: {height: [0.02, 0.2], long: [0.05, 0.25], short: [0.04, 0.2]}, synonyms: [headphones, headset, earbuds, earphones]}
  charger: {extents: {height: [0.015, 0.06], long: [0.03, 0.15], short: [0.02, 0.08]}, synonyms: [charger, adapter, power adapter, power bank, plug]}
  cable: {extents: {height: [0.003, 0.05], long: [0.1, 2.0], short: [0.003, 0.3]}, synonyms: [cable, cord, wire, usb cable, charging cable, string, rope, lace, chain]}
  lamp: {extents: {height: [0.2, 0.8], long: [0.1, 0.5], short: [0.1, 0.4]}, grasp_part: switch, synonyms: [lamp, desk lamp, table lamp, light, lantern]}
  flashlight: {extents: {height: [0.02, 0.06], long: [0.08, 0.3], short: [0.02, 0.06]}, synonyms: [flashlight, torch, penlight]}
  paper clip: {extents: {height: [0.001, 0.02], long: [0.01, 0.05], short: [0.005, 0.03]}, synonyms: [paper clip, paperclip, binder clip, clip, thumbtack, push pin, pushpin, pin]}
  glue stick: {extents: {height: [0.015, 0.2], long: [0.05, 0.2], short: [0.015, 0.06]}, synonyms: [glue stick, glue, glue bottle, tube, toothpaste, lotion, cream]}
  pencil sharpener: {extents: {height: [0.015, 0.1], long: [0.02, 0.1], short: [0.015, 0.08]}, synonyms: [pencil sharpener, sharpener]}
  wallet: {extents: {height: [0.01, 0.08], long: [0.08, 0.25], short: [0.04, 0.12]}, synonyms: [wallet, purse, card holder, pencil case, case, glasses case, pouch]}
  key: {extents: {height: [0.002, 0.03], long: [0.03, 0.1], short: [0.01, 0.05]}, synonyms: [key, keys, key ring, keychain, car key]}
  glasses: {extents: {height: [0.02, 0.06], long: [0.1, 0.16], short: [0.03, 0.16]}, synonyms: [glasses, spectacles, sunglasses, goggles]}
  watch: {extents: {height: [0.01, 0.25], long: [0.03, 0.25], short: [0.03, 0.15]}, synonyms: [watch, wristwatch, bracelet, clock, alarm clock, timer]}
  speaker: {extents: {height: [0.05, 0.35], long: [0.04, 0.3], short: [0.04, 0.25]}, synonyms: [speaker, radio, smart speaker, microphone, mic]}
  camera: {extents: {height: [0.04, 0.15], long: [0.05, 0.2], short: [0.03, 0.12]}, synonyms: [camera, webcam, camcorder]}
  trophy: {extents: {height: [0.05, 0.4], long: [0.03, 0.3], short: [0.03, 0.25]}, synonyms: [trophy, award, medal, figurine, statue, ornament, sculpture]}
  candle: {extents: {height: [0.02, 0.3], long: [0.03, 0.12], short: [0.03, 0.12]}, synonyms: [candle, tea light, candle holder]}
  picture frame: {extents: {height: [0.1, 0.5], long: [0.1, 0.5], short: [0.01, 0.2]}, synonyms: [picture frame, photo frame, frame]}
  plant: {extents: {height: [0.05, 0.8], long: [0.05, 0.5], short: [0.05, 0.5]}, synonyms: [plant, potted plant, cactus, succulent, houseplant]}
  planter: {extents: {height: [0.05, 0.4], long: [0.06, 0.4], short: [0.06, 0.4]}, open_top: true, synonyms: [planter, flower pot, plant pot, flowerpot]}
  screwdriver: {extents: {height: [0.01, 0.05], long: [0.08, 0.3], short: [0.01, 0.05]}, grasp_part: handle, synonyms: [screwdriver, allen key, hex key]}
  wrench: {extents: {height: [0.005, 0.04], long: [0.1, 0.4], short: [0.02, 0.08]}, grasp_part: handle, synonyms: [wrench, spanner, monkey wrench]}
  pliers: {extents: {height: [0.01, 0.04], long: [0.1, 0.3], short: [0.03, 0.1]}, grasp_part: handle, synonyms: [pliers, wire cutter, wire cutters, pincers]}
  drill: {extents: {height: [0.15, 0.3], long: [0.15, 0.35], short: [0.05, 0.12]}, grasp_part: handle, synonyms: [drill, power drill, electric drill, screw gun, drill driver]}
  saw: {extents: {height: [0.005, 0.05], long: [0.25, 0.7], short: [0.08, 0.2]}, grasp_part: handle, synonyms: [saw, hand saw, handsaw, hacksaw]}
  nail: {extents: {height: [0.005, 0.15], long: [0.01, 0.15], short: [0.002, 0.03]}, synonyms: [nail, tack]}
  screw: {extents: {height: [0.003, 0.12], long: [0.005, 0.12], short: [0.003, 0.03]}, synonyms: [screw, bolt, rivet]}
  nut: {extents: {height: [0.002, 0.04], long: [0.006, 0.08], short: [0.006, 0.08]}, synonyms: [nut, washer, nut and bolt, hex nut]}
  peg: {extents: {height: [0.005, 0.3], long: [0.01, 0.3], short: [0.005, 0.06]}, synonyms: [peg, dowel, pin peg, plug peg, pole, post]}
  hole: {extents: {height: [0.01, 0.5], long: [0.02, 0.6], short: [0.01, 0.5]}, part: true, synonyms: [hole, slot, socket, outlet, opening, receptacle, hole box]}
  ring: {extents: {height: [0.003, 0.06], long: [0.02, 0.2], short: [0.02, 0.2]}, synonyms: [ring, loop, hoop ring, donut, doughnut, o ring, torus]}
  tape measure: {extents: {height: [0.02, 0.1], long: [0.05, 0.6], short: [0.02, 0.1]}, synonyms: [tape measure, measuring tape, spirit level, level]}
  chisel: {extents: {height: [0.01, 0.04], long: [0.1, 0.3], short: [0.01, 0.04]}, grasp_part: handle, synonyms: [chisel, file, rasp, awl, punch]}
  clamp: {extents: {height: [0.03, 0.3], long: [0.05, 0.4], short: [0.02, 0.2]}, synonyms: [clamp, vise, vice, c clamp]}
  toolbox: {extents: {height: [0.1, 0.35], long: [0.2, 0.6], short: [0.1, 0.3]}, grasp_part: handle, synonyms: [toolbox, tool box, tool case, tackle box]}
  brush: {extents: {height: [0.01, 0.08], long: [0.08, 0.5], short: [0.01, 0.1]}, grasp_part: handle, synonyms: [brush, paintbrush, paint brush, toothbrush, hairbrush, comb, broom, dustpan]}
  paint can: {extents: {height: [0.08, 0.25], long: [0.08, 0.25], short: [0.08, 0.25]}, synonyms: [paint can, paint tin, paint pot, paint bucket]}
  bucket: {extents: {height: [0.1, 0.45], long: [0.15, 0.45], short: [0.15, 0.45]}, grasp_part: handle, open_top: true, synonyms: [bucket, pail, tub]}
  hook: {extents: {height: [0.01, 0.3], long: [0.02, 0.4], short: [0.01, 0.1]}, synonyms: [hook, hanger, coat hook, peg hook]}
  stick: {extents: {height: [0.005, 0.06], long: [0.1, 1.2], short: [0.005, 0.06]}, synonyms: [stick, rod, bar, baton, wand, dowel stick, pole stick, staff, cane]}
  pipe: {extents: {height: [0.01, 0.15], long: [0.1, 1.5], short: [0.01, 0.15]}, synonyms: [pipe, tube pipe, hose, pvc pipe]}
  plank: {extents: {height: [0.005, 0.08], long: [0.2, 1.5], short: [0.05, 0.4]}, synonyms: [plank, board, wooden board, beam, slat, panel, sheet of wood]}
  gear: {extents: {height: [0.005, 0.1], long: [0.02, 0.4], short: [0.02, 0.4]}, synonyms: [gear, cog, wheel, pulley, sprocket]}
  spring: {extents: {height: [0.005, 0.15], long: [0.01, 0.15], short: [0.005, 0.08]}, synonyms: [spring, coil]}
  glove: {extents: {height: [0.01, 0.08], long: [0.15, 0.35], short: [0.08, 0.15]}, synonyms: [glove, mitten, work glove]}
  helmet: {extents: {height: [0.08, 0.3], long: [0.15, 0.4], short: [0.15, 0.35]}, synonyms: [helmet, hard hat, cap hat, hat]}
  battery pack: {extents: {height: [0.05, 0.2], long: [0.08, 0.3], short: [0.05, 0.2]}, synonyms: [battery pack, power tool battery, car battery]}
  magnet: {extents: {height: [0.003, 0.04], long: [0.01, 0.1], short: [0.005, 0.06]}, synonyms: [magnet]}
  funnel: {extents: {height: [0.06, 0.3], long: [0.06, 0.25], short: [0.06, 0.25]}, open_top: true, synonyms: [funnel]}
  cone: {extents: {height: [0.05, 0.8], long: [0.04, 0.5], short: [0.04, 0.5]}, synonyms: [cone, traffic cone, pylon]}
  puck: {extents: {height: [0.002, 0.05], long: [0.015, 0.1], short: [0.015, 0.1]}, synonyms: [puck, hockey puck, disc, disk, checker, token, coin, poker chip, chip, washer puck]}
  basketball: {extents: {height: [0.01, 0.35], long: [0.01, 0.35], short: [0.01, 0.35]}, synonyms: [basketball, football, soccer ball, volleyball, beach ball, tennis ball, baseball, golf ball, ping pong ball, marble, bouncy ball, rubber ball, orb]}
  hoop: {extents: {height: [0.1, 1.2], long: [0.08, 0.8], short: [0.02, 0.8]}, part: true, synonyms: [hoop, basketball hoop, basket hoop, net, rim hoop, goal hoop, backboard, basketball net]}
  toy car: {extents: {height: [0.02, 0.15], long: [0.05, 0.35], short: [0.03, 0.2]}, synonyms: [toy car, car, truck, toy truck, train, toy train, vehicle, bus, tractor]}
  doll: {extents: {height: [0.05, 0.5], long: [0.05, 0.45], short: [0.03, 0.35]}, synonyms: [doll, action figure, figure, teddy bear, teddy, stuffed animal, plush, plushie, toy, puppet, rubber duck, duck]}
  dice: {extents: {height: [0.005, 0.04], long: [0.01, 0.06], short: [0.01, 0.04]}, synonyms: [dice, die, domino, dominoes]}
  lego: {extents: {height: [0.005, 0.08], long: [0.01, 0.1], short: [0.01, 0.08]}, synonyms: [lego, lego brick, building block, duplo, puzzle piece, jigsaw piece, shape, toy block]}
  cylinder: {extents: {height: [0.02, 0.5], long: [0.02, 0.3], short: [0.02, 0.3]}, synonyms: [cylinder, tube shape, column, pillar, drum]}
  pyramid: {extents: {height: [0.02, 0.3], long: [0.02, 0.3], short: [0.02, 0.3]}, synonyms: [pyramid, prism, wedge, triangle, tetrahedron]}
  racket: {extents: {height: [0.01, 0.1], long: [0.2, 1.2], short: [0.02, 0.3]}, grasp_part: handle, synonyms: [racket, racquet, bat, paddle, club, golf club, hockey stick]}
  kite: {extents: {height: [0.005, 0.1], long: [0.15, 1.0], short: [0.1, 0.8]}, synonyms: [kite, frisbee, flying disc, boomerang]}
  skateboard: {extents: {height: [0.05, 0.2], long: [0.2, 0.9], short: [0.08, 0.3]}, synonyms: [skateboard, scooter, roller skate, skate]}
  balloon: {extents: {height: [0.1, 0.6], long: [0.1, 0.5], short: [0.1, 0.5]}, synonyms: [balloon, bubble]}
  door: {articulation: hinge, extents: {height: [0.1, 2.2], long: [0.15, 1.4], short: [0.01, 0.6]}, grasp_part: handle, part: true, synonyms: [door, cabinet door, front door, gate, hatch, flap, door panel, doorway, safe door, oven door, fridge door, cupboard door]}
  window: {articulation: prismatic, extents: {height: [0.1, 1.6], long: [0.15, 1.5], short: [0.005, 0.4]}, grasp_part: handle, part: true, synonyms: [window, window pane, window frame, sash, sliding window, pane, glass window]}
  handle: {extents: {height: [0.005, 0.3], long: [0.02, 0.4], short: [0.005, 0.15]}, grasp_part: handle, part: true, synonyms: [handle, door handle, grip, drawer handle, pull handle, pull]}
  knob: {extents: {height: [0.01, 0.1], long: [0.01, 0.1], short: [0.01, 0.1]}, grasp_part: knob, part: true, synonyms: [knob, door knob, doorknob, drawer knob, pull knob]}
  lever: {articulation: hinge, extents: {height: [0.02, 0.5], long: [0.03, 0.5], short: [0.005, 0.2]}, grasp_part: lever, part: true, synonyms: [lever, handle lever, lever arm, toggle, joystick, crank]}
  dial: {articulation: screw, extents: {height: [0.005, 0.4], long: [0.02, 0.4], short: [0.005, 0.4]}, grasp_part: dial, part: true, synonyms: [dial, knob dial, rotary dial, valve, valve wheel, wheel valve, thermostat, combination lock]}
  latch: {extents: {height: [0.01, 0.15], long: [0.02, 0.2], short: [0.01, 0.1]}, part: true, synonyms: [latch, lock, padlock, bolt latch, hasp, catch]}
  shelf: {extents: {height: [0.05, 2.0], long: [0.2, 1.5], short: [0.1, 0.6]}, synonyms: [shelf, bookshelf, bookcase, shelving, rack, shelf unit, cubby, ledge, wall shelf]}
  box: {extents: {height: [0.02, 0.6], long: [0.05, 0.8], short: [0.04, 0.6]}, open_top: true, synonyms: [box, crate, storage box, shoebox, shoe box, package, parcel, chest, trunk, case box, container box, cardboard box]}
  table: {extents: {height: [0.05, 1.2], long: [0.3, 2.0], short: [0.3, 1.2]}, synonyms: [table, desk, workbench, counter, countertop, nightstand, side table, coffee table]}
  chair: {extents: {height: [0.3, 1.2], long: [0.3, 1.2], short: [0.3, 0.8]}, synonyms: [chair, stool, bench, seat, armchair, ottoman]}
  safe: {extents: {height: [0.1, 0.9], long: [0.15, 0.8], short: [0.15, 0.6]}, grasp_part: door, synonyms: [safe, lockbox, strongbox, vault, cash box]}
  wardrobe: {extents: {height: [0.2, 2.2], long: [0.3, 1.5], short: [0.2, 0.8]}, grasp_part: door, synonyms: [wardrobe, cupboard, closet, armoire, locker, dresser, sideboard]}
  curtain: {extents: {height: [0.3, 2.5], long: [0.3, 2.0], short: [0.005, 0.2]}, synonyms: [curtain, blind, drape, shade, blinds]}
  mat: {extents: {height: [0.001, 0.03], long: [0.2, 2.0], short: [0.15, 1.5]}, synonyms: [mat, rug, carpet, placemat, mouse pad, mousepad, doormat, yoga mat]}
  pillow: {extents: {height: [0.02, 0.3], long: [0.2, 2.0], short: [0.2, 1.5]}, synonyms: [pillow, cushion, blanket, quilt, sheet cloth, duvet]}
  light switch: {extents: {height: [0.02, 0.15], long: [0.02, 0.15], short: [0.005, 0.1]}, grasp_part: top, part: true, synonyms: [light switch, wall switch, toggle switch, power switch, rocker switch]}
  trash lid: {extents: {height: [0.005, 0.1], long: [0.1, 0.5], short: [0.1, 0.5]}, grasp_part: handle, part: true, synonyms: [bin lid, trash lid, garbage lid]}
  hinge: {extents: {height: [0.02, 0.3], long: [0.02, 0.3], short: [0.005, 0.1]}, part: true, synonyms: [hinge, pivot]}
  mirror: {extents: {height: [0.08, 1.2], long: [0.08, 1.0], short: [0.005, 0.6]}, synonyms: [mirror, hand mirror, vanity mirror]}
  vent: {extents: {height: [0.1, 0.8], long: [0.1, 0.6], short: [0.01, 0.5]}, synonyms: [vent, grille, grate, fan, electric fan]}
  bag: {extents: {height: [0.1, 0.6], long: [0.15, 0.7], short: [0.05, 0.4]}, grasp_part: handle, synonyms: [bag, sack, handbag, tote, backpack, rucksack, shopping bag, paper bag, plastic bag, satchel]}
  canister: {articulation: screw, extents: {height: [0.1, 0.3], long: [0.08, 0.2], short: [0.08, 0.2]}, grasp_part: lid, synonyms: [canister, cookie jar, coffee tin, tea tin, caddy]}
  bottle cap: {extents: {height: [0.005, 0.04], long: [0.015, 0.06], short: [0.015, 0.06]}, part: true, synonyms: [bottle cap, cap lid, screw cap, top cap, bottle top]}
  cooler: {extents: {height: [0.2, 0.5], long: [0.3, 0.8], short: [0.2, 0.5]}, grasp_part: lid, synonyms: [cooler, ice chest, cool box, icebox]}
  watering can: {extents: {height: [0.1, 0.35], long: [0.05, 0.45], short: [0.05, 0.2]}, grasp_part: handle, synonyms: [watering can, sprinkler can, spray bottle, sprayer, spray can, aerosol]}
  basin bowl: {extents: {height: [0.04, 0.18], long: [0.12, 0.35], short: [0.12, 0.35]}, open_top: true, synonyms: [washing bowl, mixing bowl, salad bowl, soup bowl, cereal bowl]}
  organizer: {extents: {height: [0.03, 0.2], long: [0.1, 0.45], short: [0.06, 0.3]}, open_top: true, synonyms: [organizer, desk organizer, caddy organizer, tray organizer, cutlery tray]}
  tissue box: {extents: {height: [0.05, 0.15], long: [0.1, 0.3], short: [0.08, 0.15]}, synonyms: [tissue box, kleenex box, napkin holder, napkin dispenser]}
  trash bag: {extents: {height: [0.2, 0.8], long: [0.2, 0.8], short: [0.2, 0.6]}, synonyms: [trash bag, garbage bag, bin bag, rubbish bag]}
  pencil box: {extents: {height: [0.02, 0.06], long: [0.15, 0.25], short: [0.04, 0.1]}, grasp_part: lid, synonyms: [pencil box, pen box, pencil tin, case pencil]}
  jewelry box: {articulation: hinge, extents: {height: [0.03, 0.15], long: [0.05, 0.3], short: [0.05, 0.25]}, grasp_part: lid, synonyms: [jewelry box, jewellery box, ring box, music box, gift box, trinket box]}
  medicine bottle: {extents: {height: [0.03, 0.15], long: [0.01, 0.08], short: [0.01, 0.08]}, synonyms: [medicine bottle, pill bottle, pill box, vial, test tube, flask bottle]}
  rolling pin: {extents: {height: [0.03, 0.07], long: [0.25, 0.5], short: [0.03, 0.07]}, synonyms: [rolling pin]}
  mortar: {extents: {height: [0.03, 0.12], long: [0.06, 0.18], short: [0.06, 0.18]}, open_top: true, synonyms: [mortar, mortar and pestle, ramekin, small bowl dish]}
  pestle: {extents: {height: [0.02, 0.08], long: [0.1, 0.3], short: [0.02, 0.08]}, synonyms: [pestle, masher, potato masher]}
  teabag: {extents: {height: [0.003, 0.03], long: [0.03, 0.12], short: [0.02, 0.1]}, synonyms: [teabag, tea bag, sachet, packet, pouch packet]}
  measuring cup: {extents: {height: [0.03, 0.15], long: [0.05, 0.2], short: [0.05, 0.15]}, synonyms: [measuring cup, measuring jug, scoop, ice cream scoop]}
  cake: {extents: {height: [0.03, 0.15], long: [0.05, 0.35], short: [0.05, 0.35]}, synonyms: [cake, pie, muffin, cupcake, tart]}
  cookie: {colours: [brown, yellow, orange, dark], extents: {height: [0.003, 0.04], long: [0.03, 0.2], short: [0.03, 0.2]}, synonyms: [cookie, biscuit, cracker, pancake, waffle]}
  pizza: {extents: {height: [0.005, 0.06], long: [0.15, 0.45], short: [0.15, 0.45]}, synonyms: [pizza, pizza box, flatbread]}
  cheese: {colours: [yellow, white, orange], extents: {height: [0.01, 0.1], long: [0.04, 0.2], short: [0.03, 0.12]}, synonyms: [cheese, butter, tofu, cheese block]}
  chocolate: {extents: {height: [0.005, 0.04], long: [0.02, 0.2], short: [0.01, 0.08]}, synonyms: [chocolate, chocolate bar, candy bar, candy, sweet, lollipop, granola bar, snack]}
  grapes: {extents: {height: [0.01, 0.08], long: [0.01, 0.2], short: [0.01, 0.12]}, synonyms: [grapes, grape, berry, strawberry, cherry, blueberry]}
  stamp: {extents: {height: [0.0005, 0.08], long: [0.01, 0.1], short: [0.01, 0.08]}, synonyms: [stamp, rubber stamp, sticker, label, tag, price tag]}
  paperweight: {extents: {height: [0.02, 0.25], long: [0.04, 0.4], short: [0.03, 0.2]}, synonyms: [paperweight, weight, dumbbell, kettlebell]}
  globe: {extents: {height: [0.1, 0.5], long: [0.1, 0.4], short: [0.1, 0.4]}, synonyms: [globe, world globe, snow globe]}
  axe: {extents: {height: [0.01, 0.05], long: [0.25, 0.9], short: [0.05, 0.2]}, grasp_part: handle, synonyms: [axe, hatchet, ax]}
  shovel: {extents: {height: [0.01, 0.08], long: [0.15, 1.2], short: [0.05, 0.3]}, grasp_part: handle, synonyms: [shovel, spade, trowel, scraper, putty knife]}
  crowbar: {extents: {height: [0.01, 0.06], long: [0.2, 0.8], short: [0.02, 0.06]}, synonyms: [crowbar, pry bar, prybar, lever bar]}
  multimeter: {extents: {height: [0.02, 0.08], long: [0.08, 0.25], short: [0.05, 0.12]}, synonyms: [multimeter, meter, gauge, tester]}
  soldering iron: {extents: {height: [0.02, 0.2], long: [0.15, 0.3], short: [0.02, 0.1]}, grasp_part: handle, synonyms: [soldering iron, glue gun, hot glue gun, heat gun]}
  sandpaper: {extents: {height: [0.001, 0.04], long: [0.05, 0.3], short: [0.05, 0.25]}, synonyms: [sandpaper, sanding block, sanding sponge]}
  zip tie: {extents: {height: [0.001, 0.01], long: [0.03, 0.4], short: [0.002, 0.02]}, synonyms: [zip tie, cable tie, rubber band, elastic band, hair tie]}
  carabiner: {extents: {height: [0.005, 0.03], long: [0.03, 0.15], short: [0.01, 0.08]}, synonyms: [carabiner, buckle, shackle]}
  umbrella: {extents: {height: [0.04, 0.15], long: [0.3, 1.1], short: [0.04, 0.15]}, grasp_part: handle, synonyms: [umbrella, parasol]}
  shoe: {extents: {height: [0.06, 0.35], long: [0.2, 0.35], short: [0.07, 0.14]}, synonyms: [shoe, boot, sneaker, slipper, sandal]}
  sock: {extents: {height: [0.002, 0.15], long: [0.1, 1.0], short: [0.05, 0.8]}, synonyms: [sock, shirt, t shirt, scarf, tie, belt, jacket, sweater, trousers, pants, jeans, clothes, laundry]}
  razor: {extents: {height: [0.01, 0.2], long: [0.03, 0.2], short: [0.01, 0.08]}, synonyms: [razor, shaver, trimmer, lipstick, mascara, nail polish, perfume, perfume bottle, deodorant]}
  hair dryer: {extents: {height: [0.1, 0.3], long: [0.15, 0.35], short: [0.06, 0.15]}, grasp_part: handle, synonyms: [hair dryer, hairdryer, blow dryer, iron, clothes iron, steam iron]}
  vacuum: {extents: {height: [0.05, 1.2], long: [0.2, 1.5], short: [0.05, 0.4]}, grasp_part: handle, synonyms: [vacuum, vacuum cleaner, hoover, mop, duster, feather duster]}
  tissue: {extents: {height: [0.08, 0.3], long: [0.08, 0.3], short: [0.08, 0.15]}, synonyms: [toilet paper, toilet roll, paper roll, kitchen roll]}
  ice cube tray: {extents: {height: [0.02, 0.08], long: [0.15, 0.35], short: [0.08, 0.2]}, synonyms: [ice cube tray, ice tray, muffin tin, egg carton, egg box]}
  dispenser: {extents: {height: [0.1, 0.3], long: [0.05, 0.15], short: [0.04, 0.12]}, grasp_part: top, synonyms: [dispenser, pump bottle, pump, sanitizer, hand sanitizer]}
  piggy bank: {extents: {height: [0.06, 0.2], long: [0.08, 0.25], short: [0.06, 0.2]}, synonyms: [piggy bank, money box, coin bank, jar bank]}
  target: {extents: {height: [0.005, 0.4], long: [0.005, 0.12], short: [0.005, 0.12]}, location: true, synonyms: [target, goal, goal position, target position, target location, goal location, destination, spot, mark, target marker, goal marker, target point, goal point, target area, goal area, target zone, goal zone, x, red dot, dot, target spot, goal spot, marked spot, location, position, place, target site]}
