# Common-sense default knowledge (paper §VI-B): room categories, object labels, and for every
# (object, category) pair p(at least one object of that label | a room of that category).
# The semantic model turns each p into the Poisson rate lambda = -ln(1 - p) of eq. (1).
#
# Hand-maintained. The paper took these probabilities from the Open Mind Indoor Common Sense
# database and image-search hit counts ([47]); it publishes no numbers, only (§VIII) that "the
# cereal box is mostly expected to be in a kitchen, the stapler in office rooms, and the coffee
# mug can be in almost any room in the environment except the corridor". The values below are
# our reasoned defaults, consistent with those statements and with how the simulator furnishes
# rooms (tools/sim/README.md); each object's `source` says which. README.md next to this file
# explains the file format and how the numbers are used. Loading rejects p outside [0, 1),
# unknown or missing categories, and an object that is impossible everywhere.
#
# The lists match tools/sim/world/vocabulary.h (a test checks it).

categories:
  - {name: corridor, description: "long, narrow circulation space connecting the other rooms"}
  - {name: office, description: "one- or two-person office: desks, chairs, shelves, computers"}
  - {name: kitchen, description: "pantry / kitchenette: counter, sink, fridge, coffee machine, a table"}
  - {name: meeting_room, description: "a large table with chairs, a whiteboard and a projector"}
  - {name: printer_room, description: "printers and copiers, paper shelves"}
  - {name: restroom, description: "toilets and sinks"}
  - {name: storage, description: "shelves and boxes"}

#                    corridor office kitchen meeting_room printer_room restroom storage
objects:
  # ---- search targets (paper §VIII) ----
  - name: cereal_box
    target: true
    description: "a cereal box"
    source: "paper §VIII (qualitative: mostly expected in a kitchen); values are our reasoned defaults"
    presence: {corridor: 0.01, office: 0.05, kitchen: 0.60, meeting_room: 0.02, printer_room: 0.01, restroom: 0.005, storage: 0.10}
  - name: stapler
    target: true
    description: "a desk stapler"
    source: "paper §VIII (qualitative: expected in office rooms); values are our reasoned defaults"
    presence: {corridor: 0.02, office: 0.60, kitchen: 0.03, meeting_room: 0.30, printer_room: 0.50, restroom: 0.005, storage: 0.10}
  - name: mug
    target: true
    description: "a coffee mug"
    source: "paper §VIII (qualitative: almost any room except the corridor); values are our reasoned defaults"
    presence: {corridor: 0.03, office: 0.60, kitchen: 0.80, meeting_room: 0.40, printer_room: 0.20, restroom: 0.05, storage: 0.15}

  # ---- landmarks and distractors (the simulator's other labels) ----
  - name: monitor
    description: "computer monitor"
    source: "reasoned default; offices have one per desk in the simulator's worlds"
    presence: {corridor: 0.02, office: 0.95, kitchen: 0.05, meeting_room: 0.40, printer_room: 0.30, restroom: 0.005, storage: 0.10}
  - name: keyboard
    description: "computer keyboard"
    source: "reasoned default; offices have one per desk in the simulator's worlds"
    presence: {corridor: 0.01, office: 0.95, kitchen: 0.03, meeting_room: 0.30, printer_room: 0.30, restroom: 0.005, storage: 0.10}
  - name: laptop
    description: "open laptop"
    source: "reasoned default"
    presence: {corridor: 0.02, office: 0.50, kitchen: 0.05, meeting_room: 0.40, printer_room: 0.05, restroom: 0.005, storage: 0.02}
  - name: telephone
    description: "desk telephone"
    source: "reasoned default"
    presence: {corridor: 0.02, office: 0.70, kitchen: 0.05, meeting_room: 0.40, printer_room: 0.20, restroom: 0.005, storage: 0.02}
  - name: coffee_machine
    description: "espresso / filter coffee machine"
    source: "reasoned default (paper §VI-B: a coffee machine is likely to be found in a kitchen)"
    presence: {corridor: 0.05, office: 0.05, kitchen: 0.85, meeting_room: 0.05, printer_room: 0.02, restroom: 0.005, storage: 0.05}
  - name: kettle
    description: "electric kettle"
    source: "reasoned default"
    presence: {corridor: 0.01, office: 0.05, kitchen: 0.70, meeting_room: 0.03, printer_room: 0.01, restroom: 0.005, storage: 0.05}
  - name: fridge
    description: "refrigerator"
    source: "reasoned default"
    presence: {corridor: 0.03, office: 0.03, kitchen: 0.90, meeting_room: 0.02, printer_room: 0.01, restroom: 0.005, storage: 0.05}
  - name: microwave
    description: "microwave oven"
    source: "reasoned default"
    presence: {corridor: 0.01, office: 0.02, kitchen: 0.80, meeting_room: 0.01, printer_room: 0.01, restroom: 0.005, storage: 0.05}
  - name: sink
    description: "sink"
    source: "reasoned default (kitchens and restrooms both have sinks)"
    presence: {corridor: 0.01, office: 0.02, kitchen: 0.85, meeting_room: 0.01, printer_room: 0.01, restroom: 0.95, storage: 0.02}
  - name: whiteboard
    description: "wall-mounted whiteboard"
    source: "reasoned default"
    presence: {corridor: 0.10, office: 0.30, kitchen: 0.05, meeting_room: 0.90, printer_room: 0.05, restroom: 0.005, storage: 0.10}
  - name: projector
    description: "video projector"
    source: "reasoned default"
    presence: {corridor: 0.01, office: 0.03, kitchen: 0.01, meeting_room: 0.80, printer_room: 0.01, restroom: 0.005, storage: 0.10}
  - name: printer
    description: "office laser printer"
    source: "reasoned default"
    presence: {corridor: 0.05, office: 0.20, kitchen: 0.02, meeting_room: 0.10, printer_room: 0.95, restroom: 0.005, storage: 0.10}
  - name: book
    description: "a book"
    source: "reasoned default"
    presence: {corridor: 0.05, office: 0.80, kitchen: 0.10, meeting_room: 0.30, printer_room: 0.10, restroom: 0.02, storage: 0.30}
  - name: binder
    description: "a ring binder"
    source: "reasoned default"
    presence: {corridor: 0.05, office: 0.80, kitchen: 0.05, meeting_room: 0.30, printer_room: 0.40, restroom: 0.01, storage: 0.40}
  - name: plant
    description: "potted plant"
    source: "reasoned default"
    presence: {corridor: 0.30, office: 0.35, kitchen: 0.30, meeting_room: 0.40, printer_room: 0.10, restroom: 0.20, storage: 0.05}
  - name: trash_bin
    description: "waste-paper bin"
    source: "reasoned default"
    presence: {corridor: 0.40, office: 0.85, kitchen: 0.90, meeting_room: 0.50, printer_room: 0.60, restroom: 0.90, storage: 0.20}
  - name: toilet
    description: "toilet"
    source: "reasoned default"
    presence: {corridor: 0.001, office: 0.001, kitchen: 0.001, meeting_room: 0.001, printer_room: 0.001, restroom: 0.95, storage: 0.001}
  - name: cardboard_box
    description: "storage box"
    source: "reasoned default"
    presence: {corridor: 0.10, office: 0.30, kitchen: 0.20, meeting_room: 0.05, printer_room: 0.40, restroom: 0.02, storage: 0.90}
