# Training floor plan for avs-learn-knowledge (offboard/knowledge/README.md): a research wing,
# a 40 m x 2 m corridor with offices, a kitchen, two restrooms, a printer room, storage and a
# meeting room. Rooms and doors only (an annotated floor plan, like the COLD annotations the
# paper counted over); the world-file schema is tools/sim/README.md.
name: wing_a

rooms:
  - {id: corridor, category: corridor, polygon: [[0, 6], [40, 6], [40, 8], [0, 8]]}
  - {id: office_n1, category: office, polygon: [[0, 8], [4, 8], [4, 13], [0, 13]]}
  - {id: office_n2, category: office, polygon: [[4, 8], [8, 8], [8, 13], [4, 13]]}
  - {id: office_n3, category: office, polygon: [[8, 8], [12, 8], [12, 13], [8, 13]]}
  - {id: office_n4, category: office, polygon: [[12, 8], [16, 8], [16, 13], [12, 13]]}
  - {id: office_n5, category: office, polygon: [[16, 8], [20, 8], [20, 13], [16, 13]]}
  - {id: kitchen, category: kitchen, polygon: [[20, 8], [26, 8], [26, 13], [20, 13]]}
  - {id: restroom_w, category: restroom, polygon: [[26, 8], [29, 8], [29, 11.5], [26, 11.5]]}
  - {id: restroom_m, category: restroom, polygon: [[29, 8], [32, 8], [32, 11.5], [29, 11.5]]}
  - {id: printer_room, category: printer_room, polygon: [[32, 8], [35, 8], [35, 11.5], [32, 11.5]]}
  - {id: storage_n, category: storage, polygon: [[35, 8], [40, 8], [40, 10.2], [35, 10.2]]}
  - {id: meeting_room, category: meeting_room, polygon: [[0, 0], [8, 0], [8, 6], [0, 6]]}
  - {id: office_s1, category: office, polygon: [[8, 0], [12, 0], [12, 6], [8, 6]]}
  - {id: office_s2, category: office, polygon: [[12, 0], [16, 0], [16, 6], [12, 6]]}
  - {id: office_s3, category: office, polygon: [[16, 0], [20, 0], [20, 6], [16, 6]]}
  - {id: office_s4, category: office, polygon: [[20, 0], [24, 0], [24, 6], [20, 6]]}
  - {id: office_s5, category: office, polygon: [[24, 0], [29, 0], [29, 6], [24, 6]]}
  - {id: office_s6, category: office, polygon: [[29, 0], [34, 0], [34, 6], [29, 6]]}
  - {id: storage_s, category: storage, polygon: [[34, 3], [37, 3], [37, 6], [34, 6]]}
  - {id: kitchenette, category: kitchen, polygon: [[37, 1], [40, 1], [40, 6], [37, 6]]}

doors:
  - {id: d01_corridor_office_n1, rooms: [corridor, office_n1], center: [1, 8], width: 0.9}
  - {id: d02_corridor_office_n2, rooms: [corridor, office_n2], center: [5, 8], width: 0.9}
  - {id: d03_corridor_office_n3, rooms: [corridor, office_n3], center: [9, 8], width: 0.9}
  - {id: d04_corridor_office_n4, rooms: [corridor, office_n4], center: [13, 8], width: 0.9}
  - {id: d05_corridor_office_n5, rooms: [corridor, office_n5], center: [17, 8], width: 0.9}
  - {id: d06_corridor_kitchen, rooms: [corridor, kitchen], center: [21, 8], width: 0.9}
  - {id: d07_corridor_restroom_w, rooms: [corridor, restroom_w], center: [27, 8], width: 0.9}
  - {id: d08_corridor_restroom_m, rooms: [corridor, restroom_m], center: [30, 8], width: 0.9}
  - {id: d09_corridor_printer_room, rooms: [corridor, printer_room], center: [33.5, 8], width: 0.9}
  - {id: d10_corridor_storage_n, rooms: [corridor, storage_n], center: [37.5, 8], width: 0.9}
  - {id: d11_corridor_meeting_room, rooms: [corridor, meeting_room], center: [1, 6], width: 0.9}
  - {id: d12_corridor_meeting_room, rooms: [corridor, meeting_room], center: [7, 6], width: 0.9}
  - {id: d13_corridor_office_s1, rooms: [corridor, office_s1], center: [10, 6], width: 0.9}
  - {id: d14_corridor_office_s2, rooms: [corridor, office_s2], center: [14, 6], width: 0.9}
  - {id: d15_corridor_office_s3, rooms: [corridor, office_s3], center: [18, 6], width: 0.9}
  - {id: d16_corridor_office_s4, rooms: [corridor, office_s4], center: [22, 6], width: 0.9}
  - {id: d17_office_s1_office_s2, rooms: [office_s1, office_s2], center: [12, 3], width: 0.9}
  - {id: d18_corridor_office_s5, rooms: [corridor, office_s5], center: [25, 6], width: 0.9}
  - {id: d19_corridor_office_s6, rooms: [corridor, office_s6], center: [30, 6], width: 0.9}
  - {id: d20_corridor_storage_s, rooms: [corridor, storage_s], center: [35.5, 6], width: 0.9}
  - {id: d21_corridor_kitchenette, rooms: [corridor, kitchenette], center: [38.5, 6], width: 0.9}

robot: {start: [1, 7, 0.0]}
