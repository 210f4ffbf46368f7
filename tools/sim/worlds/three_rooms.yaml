# The paper's qualitative environment (Aydemir et al. 2013, §VIII-C, Fig. 11): a
# corridor with three rooms off it — office1, the kitchen and office2 — in that
# order from the corridor's west end, where runs (a), (c) and (f) start:
#
#   y 6..10   | office1 |                                  +---------+
#   y 4..6    | corridor, 12 m x 2 m ----------------------| office2 |  y 2..8
#   y 0..4          | kitchen |                            +---------+
#             x 0   4       9                           12        16
#
# office1's door is the first doorway on the robot's left (run a); the kitchen
# door comes next along the corridor (close it for run c); office2 is reached
# only through the east end of the corridor (block that stretch for run f).
# No search targets: the benchmark places them per trial (tools/sim/README.md).
name: three_rooms

rooms:
  - {id: corridor, category: corridor, polygon: [[0, 4], [12, 4], [12, 6], [0, 6]]}
  - {id: office1, category: office, polygon: [[0, 6], [5, 6], [5, 10], [0, 10]]}
  - {id: kitchen, category: kitchen, polygon: [[4, 0], [9, 0], [9, 4], [4, 4]]}
  - id: office2
    category: office
    polygon: [[12, 2], [16, 2], [16, 8], [12, 8]]
    appearance: {floor_pattern: wood, floor_rgb: [150, 110, 70]}   # overrides the office default

doors:
  - {id: d_office1, rooms: [corridor, office1], center: [2.5, 6.0], width: 0.9, open: true}
  - {id: d_kitchen, rooms: [corridor, kitchen], center: [7.5, 4.0], width: 0.9, open: true}
  - {id: d_office2, rooms: [corridor, office2], center: [12.0, 5.0], width: 0.9, open: true}

furniture:  # size: [width, depth, height]; front faces the furniture's -y (yaw 0: back to a north wall)
  # office1
  - {id: o1_desk, room: office1, type: desk, center: [2.2, 9.59], size: [1.6, 0.8, 0.72], yaw: 0}
  - {id: o1_chair, room: office1, type: chair, center: [2.2, 8.85], size: [0.5, 0.5, 0.9], yaw: 3.14159}
  - {id: o1_bookcase, room: office1, type: bookcase, center: [4.8, 8.0], size: [0.8, 0.38, 1.9], yaw: -1.5708}
  - {id: o1_shelf, room: office1, type: shelf, center: [0.21, 7.8], size: [0.8, 0.4, 1.2], yaw: 1.5708}
  # kitchen
  - {id: k_counter, room: kitchen, type: counter, center: [6.0, 0.31], size: [3.0, 0.6, 0.9], yaw: 3.14159}
  - {id: k_cabinet, room: kitchen, type: cabinet, center: [4.31, 2.3], size: [1.0, 0.6, 0.9], yaw: 1.5708}
  - {id: k_table, room: kitchen, type: table, center: [6.0, 2.5], size: [1.2, 0.8, 0.75], yaw: 0}
  - {id: k_chair_s, room: kitchen, type: chair, center: [6.0, 1.75], size: [0.45, 0.45, 0.9], yaw: 3.14159}
  - {id: k_chair_n, room: kitchen, type: chair, center: [6.0, 3.25], size: [0.45, 0.45, 0.9], yaw: 0}
  # office2
  - {id: o2_desk_a, room: office2, type: desk, center: [15.59, 3.4], size: [1.6, 0.8, 0.72], yaw: -1.5708}
  - {id: o2_chair_a, room: office2, type: chair, center: [14.85, 3.4], size: [0.5, 0.5, 0.9], yaw: 1.5708}
  - {id: o2_desk_b, room: office2, type: desk, center: [15.59, 6.6], size: [1.6, 0.8, 0.72], yaw: -1.5708}
  - {id: o2_chair_b, room: office2, type: chair, center: [14.85, 6.6], size: [0.5, 0.5, 0.9], yaw: 1.5708}
  - {id: o2_shelf, room: office2, type: shelf, center: [13.6, 7.79], size: [1.0, 0.4, 1.2], yaw: 0}

objects:  # landmarks and distractors; 'on' + offset in the furniture frame, or a free position
  # office1
  - {id: o1_monitor, label: monitor, on: o1_desk, offset: [0.0, 0.12]}
  - {id: o1_keyboard, label: keyboard, on: o1_desk, offset: [0.0, -0.2]}
  - {id: o1_phone, label: telephone, on: o1_desk, offset: [0.6, 0.1]}
  - {id: o1_book_1, label: book, on: o1_bookcase, level: 1, offset: [-0.2, 0.0]}
  - {id: o1_book_2, label: book, on: o1_bookcase, level: 1, offset: [-0.15, 0.0]}
  - {id: o1_binder, label: binder, on: o1_shelf, level: 0, offset: [0.2, 0.0]}
  - {id: o1_plant, label: plant, position: [0.3, 9.7]}
  # kitchen
  - {id: k_coffee_machine, label: coffee_machine, on: k_counter, offset: [1.1, 0.05]}
  - {id: k_sink, label: sink, on: k_counter, offset: [0.0, 0.0]}
  - {id: k_microwave, label: microwave, on: k_counter, offset: [-1.1, 0.05]}
  - {id: k_kettle, label: kettle, on: k_cabinet, offset: [0.2, 0.0]}
  - {id: k_fridge, label: fridge, position: [8.6, 0.35], yaw: 3.14159}
  # office2
  - {id: o2_monitor_a, label: monitor, on: o2_desk_a, offset: [0.0, 0.12]}
  - {id: o2_keyboard_a, label: keyboard, on: o2_desk_a, offset: [0.0, -0.2]}
  - {id: o2_monitor_b, label: monitor, on: o2_desk_b, offset: [0.0, 0.12]}
  - {id: o2_keyboard_b, label: keyboard, on: o2_desk_b, offset: [0.0, -0.2]}
  - {id: o2_laptop, label: laptop, on: o2_desk_b, offset: [0.55, -0.05]}
  - {id: o2_binder, label: binder, on: o2_shelf, level: 1, offset: [-0.3, 0.0]}
  - {id: o2_plant, label: plant, position: [12.3, 2.3]}
  - {id: o2_bin, label: trash_bin, position: [15.75, 5.0]}

robot: {start: [1.0, 5.0, 0.0]}  # west end of the corridor, facing east
