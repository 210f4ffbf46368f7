# Training floor plan for avs-learn-knowledge (offboard/knowledge/README.md): a small lab floor,
# two corridors at a right angle with square offices, a kitchen, storage rooms, a printer room,
# restrooms and a meeting room. Rooms and doors only (an annotated floor plan); the world-file
# schema is tools/sim/README.md.
name: small_lab

rooms:
  - {id: corridor, category: corridor, polygon: [[0, 4], [18, 4], [18, 6], [0, 6]]}
  - {id: corridor_east, category: corridor, polygon: [[18, 0], [20, 0], [20, 14], [18, 14]]}
  - {id: office_n1, category: office, polygon: [[0, 6], [4, 6], [4, 10], [0, 10]]}
  - {id: office_n2, category: office, polygon: [[4, 6], [8, 6], [8, 10], [4, 10]]}
  - {id: kitchen_n3, category: kitchen, polygon: [[8, 6], [12, 6], [12, 10], [8, 10]]}
  - {id: storage_n4, category: storage, polygon: [[12, 6], [15, 6], [15, 9], [12, 9]]}
  - {id: printer_room_n5, category: printer_room, polygon: [[15, 6], [18, 6], [18, 9.5], [15, 9.5]]}
  - {id: office_s1, category: office, polygon: [[0, 0], [4, 0], [4, 4], [0, 4]]}
  - {id: office_s2, category: office, polygon: [[4, 0], [8, 0], [8, 4], [4, 4]]}
  - {id: restroom_s3, category: restroom, polygon: [[8, 1], [10.5, 1], [10.5, 4], [8, 4]]}
  - {id: storage_s4, category: storage, polygon: [[10.5, 1.5], [14, 1.5], [14, 4], [10.5, 4]]}
  - {id: office_s5, category: office, polygon: [[14, 0], [18, 0], [18, 4], [14, 4]]}
  - {id: office_e1, category: office, polygon: [[20, 0], [25, 0], [25, 4.5], [20, 4.5]]}
  - {id: meeting_room_e2, category: meeting_room, polygon: [[20, 4.5], [25, 4.5], [25, 9.5], [20, 9.5]]}
  - {id: office_e3, category: office, polygon: [[20, 9.5], [25, 9.5], [25, 14], [20, 14]]}
  - {id: restroom_e, category: restroom, polygon: [[15, 10], [18, 10], [18, 13], [15, 13]]}

doors:
  - {id: d01_corridor_corridor_east, rooms: [corridor, corridor_east], center: [18, 5], width: 0.9}
  - {id: d02_corridor_office_n1, rooms: [corridor, office_n1], center: [2, 6], width: 0.9}
  - {id: d03_corridor_office_n2, rooms: [corridor, office_n2], center: [6, 6], width: 0.9}
  - {id: d04_corridor_kitchen_n3, rooms: [corridor, kitchen_n3], center: [10, 6], width: 0.9}
  - {id: d05_corridor_storage_n4, rooms: [corridor, storage_n4], center: [13.5, 6], width: 0.9}
  - {id: d06_corridor_printer_room_n5, rooms: [corridor, printer_room_n5], center: [16.5, 6], width: 0.9}
  - {id: d07_corridor_office_s1, rooms: [corridor, office_s1], center: [2, 4], width: 0.9}
  - {id: d08_corridor_office_s2, rooms: [corridor, office_s2], center: [6, 4], width: 0.9}
  - {id: d09_corridor_restroom_s3, rooms: [corridor, restroom_s3], center: [9.25, 4], width: 0.9}
  - {id: d10_corridor_storage_s4, rooms: [corridor, storage_s4], center: [12.25, 4], width: 0.9}
  - {id: d11_corridor_office_s5, rooms: [corridor, office_s5], center: [16, 4], width: 0.9}
  - {id: d12_corridor_east_office_e1, rooms: [corridor_east, office_e1], center: [20, 2.25], width: 0.9}
  - {id: d13_corridor_east_meeting_room_e2, rooms: [corridor_east, meeting_room_e2], center: [20, 7], width: 0.9}
  - {id: d14_corridor_east_office_e3, rooms: [corridor_east, office_e3], center: [20, 11.75], width: 0.9}
  - {id: d15_corridor_east_restroom_e, rooms: [corridor_east, restroom_e], center: [18, 11.5], width: 0.9}

robot: {start: [1, 5, 0.0]}
