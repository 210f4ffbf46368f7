# Training floor plan for avs-learn-knowledge (offboard/knowledge/README.md): an open-plan office
# next to two meeting rooms, a kitchen, restrooms, a printer room, storage and small offices off
# a 30 m corridor. Rooms and doors only (an annotated floor plan); the world-file schema is
# tools/sim/README.md.
name: open_plan

rooms:
  - {id: corridor, category: corridor, polygon: [[0, 10], [30, 10], [30, 12.5], [0, 12.5]]}
  - {id: open_plan, category: office, polygon: [[0, 12.5], [12, 12.5], [12, 20.5], [0, 20.5]]}
  - {id: meeting_large, category: meeting_room, polygon: [[12, 12.5], [19, 12.5], [19, 19], [12, 19]]}
  - {id: meeting_small, category: meeting_room, polygon: [[19, 12.5], [23, 12.5], [23, 17.5], [19, 17.5]]}
  - {id: office_n1, category: office, polygon: [[23, 12.5], [26.5, 12.5], [26.5, 17.5], [23, 17.5]]}
  - {id: office_n2, category: office, polygon: [[26.5, 12.5], [30, 12.5], [30, 17.5], [26.5, 17.5]]}
  - {id: kitchen, category: kitchen, polygon: [[0, 5], [8, 5], [8, 10], [0, 10]]}
  - {id: restroom_1, category: restroom, polygon: [[8, 6.5], [10.5, 6.5], [10.5, 10], [8, 10]]}
  - {id: restroom_2, category: restroom, polygon: [[10.5, 6.5], [13, 6.5], [13, 10], [10.5, 10]]}
  - {id: printer_room, category: printer_room, polygon: [[13, 6], [17, 6], [17, 10], [13, 10]]}
  - {id: storage, category: storage, polygon: [[17, 7.5], [20, 7.5], [20, 10], [17, 10]]}
  - {id: office_s1, category: office, polygon: [[20, 5], [25, 5], [25, 10], [20, 10]]}
  - {id: office_s2, category: office, polygon: [[25, 5], [30, 5], [30, 10], [25, 10]]}

doors:
  - {id: d01_corridor_open_plan, rooms: [corridor, open_plan], center: [2, 12.5], width: 0.9}
  - {id: d02_corridor_open_plan, rooms: [corridor, open_plan], center: [10, 12.5], width: 0.9}
  - {id: d03_corridor_meeting_large, rooms: [corridor, meeting_large], center: [13, 12.5], width: 0.9}
  - {id: d04_open_plan_meeting_large, rooms: [open_plan, meeting_large], center: [12, 15], width: 0.9}
  - {id: d05_corridor_meeting_small, rooms: [corridor, meeting_small], center: [21, 12.5], width: 0.9}
  - {id: d06_corridor_office_n1, rooms: [corridor, office_n1], center: [24, 12.5], width: 0.9}
  - {id: d07_corridor_office_n2, rooms: [corridor, office_n2], center: [27.5, 12.5], width: 0.9}
  - {id: d08_corridor_kitchen, rooms: [corridor, kitchen], center: [4, 10], width: 0.9}
  - {id: d09_corridor_restroom_1, rooms: [corridor, restroom_1], center: [9.25, 10], width: 0.9}
  - {id: d10_corridor_restroom_2, rooms: [corridor, restroom_2], center: [11.75, 10], width: 0.9}
  - {id: d11_corridor_printer_room, rooms: [corridor, printer_room], center: [15, 10], width: 0.9}
  - {id: d12_corridor_storage, rooms: [corridor, storage], center: [18.5, 10], width: 0.9}
  - {id: d13_corridor_office_s1, rooms: [corridor, office_s1], center: [21, 10], width: 0.9}
  - {id: d14_corridor_office_s2, rooms: [corridor, office_s2], center: [26, 10], width: 0.9}
  - {id: d15_office_s1_office_s2, rooms: [office_s1, office_s2], center: [25, 7.5], width: 0.9}

robot: {start: [1, 11, 0.0]}
