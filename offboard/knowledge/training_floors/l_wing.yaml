# Training floor plan for avs-learn-knowledge (offboard/knowledge/README.md): an L-shaped
# corridor and a second corridor joined to it, with offices, two kitchens, meeting rooms,
# restrooms, a printer room and storage rooms. Rooms and doors only (an annotated floor plan);
# the world-file schema is tools/sim/README.md.
name: l_wing

rooms:
  - {id: corridor_l, category: corridor, polygon: [[0, 5], [30, 5], [30, 7], [2, 7], [2, 25], [0, 25]]}
  - {id: corridor_top, category: corridor, polygon: [[0, 25], [20, 25], [20, 27], [0, 27]]}
  - {id: office_h1, category: office, polygon: [[7, 7], [11.5, 7], [11.5, 12], [7, 12]]}
  - {id: office_h2, category: office, polygon: [[11.5, 7], [16, 7], [16, 12], [11.5, 12]]}
  - {id: kitchen_h3, category: kitchen, polygon: [[16, 7], [22, 7], [22, 12], [16, 12]]}
  - {id: office_h4, category: office, polygon: [[22, 7], [26.5, 7], [26.5, 12], [22, 12]]}
  - {id: printer_h, category: printer_room, polygon: [[26.5, 7], [30, 7], [30, 10], [26.5, 10]]}
  - {id: office_s1, category: office, polygon: [[0, 0], [4.5, 0], [4.5, 5], [0, 5]]}
  - {id: office_s2, category: office, polygon: [[4.5, 0], [9, 0], [9, 5], [4.5, 5]]}
  - {id: meeting_room_s3, category: meeting_room, polygon: [[9, 0], [16, 0], [16, 5], [9, 5]]}
  - {id: restroom_s4, category: restroom, polygon: [[16, 0], [19, 0], [19, 5], [16, 5]]}
  - {id: restroom_s5, category: restroom, polygon: [[19, 0], [22, 0], [22, 5], [19, 5]]}
  - {id: office_s6, category: office, polygon: [[22, 0], [26.5, 0], [26.5, 5], [22, 5]]}
  - {id: storage_s7, category: storage, polygon: [[26.5, 0], [30, 0], [30, 5], [26.5, 5]]}
  - {id: office_v1, category: office, polygon: [[2, 12], [7, 12], [7, 16], [2, 16]]}
  - {id: office_v2, category: office, polygon: [[2, 16], [7, 16], [7, 19.5], [2, 19.5]]}
  - {id: storage_v3, category: storage, polygon: [[2, 19.5], [7, 19.5], [7, 21.5], [2, 21.5]]}
  - {id: office_v4, category: office, polygon: [[2, 21.5], [7, 21.5], [7, 25], [2, 25]]}
  - {id: office_t1, category: office, polygon: [[0, 27], [4, 27], [4, 32], [0, 32]]}
  - {id: office_t2, category: office, polygon: [[4, 27], [8, 27], [8, 32], [4, 32]]}
  - {id: meeting_room_t3, category: meeting_room, polygon: [[8, 27], [14, 27], [14, 32], [8, 32]]}
  - {id: kitchen_t4, category: kitchen, polygon: [[14, 27], [17.5, 27], [17.5, 32], [14, 32]]}
  - {id: storage_t, category: storage, polygon: [[17.5, 27], [20, 27], [20, 30], [17.5, 30]]}
  - {id: office_t5, category: office, polygon: [[7, 21], [12, 21], [12, 25], [7, 25]]}
  - {id: restroom_t, category: restroom, polygon: [[12, 22], [15, 22], [15, 25], [12, 25]]}

doors:
  - {id: d01_corridor_l_corridor_top, rooms: [corridor_l, corridor_top], center: [1, 25], width: 0.9}
  - {id: d02_corridor_l_office_h1, rooms: [corridor_l, office_h1], center: [8, 7], width: 0.9}
  - {id: d03_corridor_l_office_h2, rooms: [corridor_l, office_h2], center: [12.5, 7], width: 0.9}
  - {id: d04_corridor_l_kitchen_h3, rooms: [corridor_l, kitchen_h3], center: [17, 7], width: 0.9}
  - {id: d05_corridor_l_office_h4, rooms: [corridor_l, office_h4], center: [23, 7], width: 0.9}
  - {id: d06_corridor_l_printer_h, rooms: [corridor_l, printer_h], center: [27.5, 7], width: 0.9}
  - {id: d07_corridor_l_office_s1, rooms: [corridor_l, office_s1], center: [2.25, 5], width: 0.9}
  - {id: d08_corridor_l_office_s2, rooms: [corridor_l, office_s2], center: [6.75, 5], width: 0.9}
  - {id: d09_corridor_l_meeting_room_s3, rooms: [corridor_l, meeting_room_s3], center: [12.5, 5], width: 0.9}
  - {id: d10_corridor_l_restroom_s4, rooms: [corridor_l, restroom_s4], center: [17.5, 5], width: 0.9}
  - {id: d11_corridor_l_restroom_s5, rooms: [corridor_l, restroom_s5], center: [20.5, 5], width: 0.9}
  - {id: d12_corridor_l_office_s6, rooms: [corridor_l, office_s6], center: [24.25, 5], width: 0.9}
  - {id: d13_corridor_l_storage_s7, rooms: [corridor_l, storage_s7], center: [28.25, 5], width: 0.9}
  - {id: d14_corridor_l_office_v1, rooms: [corridor_l, office_v1], center: [2, 14], width: 0.9}
  - {id: d15_corridor_l_office_v2, rooms: [corridor_l, office_v2], center: [2, 17.75], width: 0.9}
  - {id: d16_corridor_l_storage_v3, rooms: [corridor_l, storage_v3], center: [2, 20.5], width: 0.9}
  - {id: d17_corridor_l_office_v4, rooms: [corridor_l, office_v4], center: [2, 23.25], width: 0.9}
  - {id: d18_office_v1_office_v2, rooms: [office_v1, office_v2], center: [4.5, 16], width: 0.9}
  - {id: d19_corridor_top_office_t1, rooms: [corridor_top, office_t1], center: [2, 27], width: 0.9}
  - {id: d20_corridor_top_office_t2, rooms: [corridor_top, office_t2], center: [6, 27], width: 0.9}
  - {id: d21_corridor_top_meeting_room_t3, rooms: [corridor_top, meeting_room_t3], center: [11, 27], width: 0.9}
  - {id: d22_corridor_top_kitchen_t4, rooms: [corridor_top, kitchen_t4], center: [15.75, 27], width: 0.9}
  - {id: d23_corridor_top_storage_t, rooms: [corridor_top, storage_t], center: [18.75, 27], width: 0.9}
  - {id: d24_corridor_top_office_t5, rooms: [corridor_top, office_t5], center: [9.5, 25], width: 0.9}
  - {id: d25_corridor_top_restroom_t, rooms: [corridor_top, restroom_t], center: [13.5, 25], width: 0.9}

robot: {start: [1, 6, 0.0]}
