# The paper's test floor (Aydemir et al. 2013, §VIII): the 6th floor of CAS, KTH —
# 33 m x 12 m, a corridor connecting 12 offices, a kitchen and a meeting room (15 rooms).
# The real floor plan is not published; this is a plausible reconstruction:
#   y 7..12  | office_01 .. office_06 (4.5 m wide each)      | kitchen (6 m) |
#   y 5..7   | corridor, 33 m x 2 m; the robot starts at its west (left) end  |
#   y 0..5   | office_07..09 | meeting_room (6 m) | office_10..12          |
# Offices alternate between two-person (two desks) and one-person (desk + visitor
# table) layouts. Doors are 0.9 m wide, all open. No search targets: the benchmark
# places cereal_box / stapler / mug per trial on support surfaces (README.md).
# Schema: tools/sim/README.md. Frames: map, metres, radians.
name: cas_floor
wall_height_m: 2.6
door_height_m: 2.0

rooms:
  - {id: corridor, category: corridor, polygon: [[0, 5], [33, 5], [33, 7], [0, 7]]}  # corridor: 33 m x 2 m, the spine of the floor
  - {id: office_01, category: office, polygon: [[0, 7], [4.5, 7], [4.5, 12], [0, 12]]}  # two-person office
  - {id: office_02, category: office, polygon: [[4.5, 7], [9, 7], [9, 12], [4.5, 12]]}  # one-person office
  - {id: office_03, category: office, polygon: [[9, 7], [13.5, 7], [13.5, 12], [9, 12]]}  # two-person office
  - {id: office_04, category: office, polygon: [[13.5, 7], [18, 7], [18, 12], [13.5, 12]]}  # one-person office
  - {id: office_05, category: office, polygon: [[18, 7], [22.5, 7], [22.5, 12], [18, 12]]}  # two-person office
  - {id: office_06, category: office, polygon: [[22.5, 7], [27, 7], [27, 12], [22.5, 12]]}  # one-person office
  - {id: kitchen, category: kitchen, polygon: [[27, 7], [33, 7], [33, 12], [27, 12]]}  # kitchen / pantry
  - {id: office_07, category: office, polygon: [[0, 0], [4.5, 0], [4.5, 5], [0, 5]]}  # one-person office
  - {id: office_08, category: office, polygon: [[4.5, 0], [9, 0], [9, 5], [4.5, 5]]}  # two-person office
  - {id: office_09, category: office, polygon: [[9, 0], [13.5, 0], [13.5, 5], [9, 5]]}  # one-person office
  - {id: meeting_room, category: meeting_room, polygon: [[13.5, 0], [19.5, 0], [19.5, 5], [13.5, 5]]}  # meeting room
  - {id: office_10, category: office, polygon: [[19.5, 0], [24, 0], [24, 5], [19.5, 5]]}  # two-person office
  - {id: office_11, category: office, polygon: [[24, 0], [28.5, 0], [28.5, 5], [24, 5]]}  # one-person office
  - {id: office_12, category: office, polygon: [[28.5, 0], [33, 0], [33, 5], [28.5, 5]]}  # two-person office

doors:  # 0.9 m openings in the corridor walls
  - {id: door_office_01, rooms: [corridor, office_01], center: [0.8, 7], width: 0.9, open: true}
  - {id: door_office_02, rooms: [corridor, office_02], center: [5.3, 7], width: 0.9, open: true}
  - {id: door_office_03, rooms: [corridor, office_03], center: [9.8, 7], width: 0.9, open: true}
  - {id: door_office_04, rooms: [corridor, office_04], center: [14.3, 7], width: 0.9, open: true}
  - {id: door_office_05, rooms: [corridor, office_05], center: [18.8, 7], width: 0.9, open: true}
  - {id: door_office_06, rooms: [corridor, office_06], center: [23.3, 7], width: 0.9, open: true}
  - {id: door_office_07, rooms: [corridor, office_07], center: [0.8, 5], width: 0.9, open: true}
  - {id: door_office_08, rooms: [corridor, office_08], center: [5.3, 5], width: 0.9, open: true}
  - {id: door_office_09, rooms: [corridor, office_09], center: [9.8, 5], width: 0.9, open: true}
  - {id: door_office_10, rooms: [corridor, office_10], center: [20.3, 5], width: 0.9, open: true}
  - {id: door_office_11, rooms: [corridor, office_11], center: [24.8, 5], width: 0.9, open: true}
  - {id: door_office_12, rooms: [corridor, office_12], center: [29.3, 5], width: 0.9, open: true}
  - {id: door_kitchen, rooms: [corridor, kitchen], center: [27.8, 7], width: 0.9, open: true}
  - {id: door_meeting_w, rooms: [corridor, meeting_room], center: [14.3, 5], width: 0.9, open: true}
  - {id: door_meeting_e, rooms: [corridor, meeting_room], center: [18.7, 5], width: 0.9, open: true}

furniture:  # size: [width, depth, height]; front faces the furniture's -y (yaw 0: back to a north wall)
  # office_01
  - {id: o01_desk_a, room: office_01, type: desk, center: [1.15, 11.59], size: [1.6, 0.8, 0.72], yaw: 0}
  - {id: o01_chair_a, room: office_01, type: chair, center: [1.15, 10.85], size: [0.5, 0.5, 0.9], yaw: 3.14159}
  - {id: o01_desk_b, room: office_01, type: desk, center: [3.35, 11.59], size: [1.6, 0.8, 0.72], yaw: 0}
  - {id: o01_chair_b, room: office_01, type: chair, center: [3.35, 10.85], size: [0.5, 0.5, 0.9], yaw: 3.14159}
  - {id: o01_bookcase, room: office_01, type: bookcase, center: [4.3, 8.6], size: [0.8, 0.38, 1.9], yaw: -1.5708}
  - {id: o01_shelf, room: office_01, type: shelf, center: [0.21, 9.3], size: [0.8, 0.4, 1.2], yaw: 1.5708}
  # office_02
  - {id: o02_desk_a, room: office_02, type: desk, center: [6.9, 11.59], size: [1.6, 0.8, 0.72], yaw: 0}
  - {id: o02_chair_a, room: office_02, type: chair, center: [6.9, 10.85], size: [0.5, 0.5, 0.9], yaw: 3.14159}
  - {id: o02_table, room: office_02, type: table, center: [7.1, 8.9], size: [0.8, 0.8, 0.72], yaw: 0}
  - {id: o02_chair_v1, room: office_02, type: chair, center: [6.45, 8.9], size: [0.45, 0.45, 0.9], yaw: 1.5708}
  - {id: o02_chair_v2, room: office_02, type: chair, center: [7.75, 8.9], size: [0.45, 0.45, 0.9], yaw: -1.5708}
  - {id: o02_bookcase, room: office_02, type: bookcase, center: [8.8, 9], size: [0.8, 0.38, 1.9], yaw: -1.5708}
  - {id: o02_shelf, room: office_02, type: shelf, center: [4.71, 9.3], size: [0.8, 0.4, 1.2], yaw: 1.5708}
  # office_03
  - {id: o03_desk_a, room: office_03, type: desk, center: [10.15, 11.59], size: [1.6, 0.8, 0.72], yaw: 0}
  - {id: o03_chair_a, room: office_03, type: chair, center: [10.15, 10.85], size: [0.5, 0.5, 0.9], yaw: 3.14159}
  - {id: o03_desk_b, room: office_03, type: desk, center: [12.35, 11.59], size: [1.6, 0.8, 0.72], yaw: 0}
  - {id: o03_chair_b, room: office_03, type: chair, center: [12.35, 10.85], size: [0.5, 0.5, 0.9], yaw: 3.14159}
  - {id: o03_bookcase, room: office_03, type: bookcase, center: [13.3, 8.6], size: [0.8, 0.38, 1.9], yaw: -1.5708}
  - {id: o03_shelf, room: office_03, type: shelf, center: [9.21, 9.3], size: [0.8, 0.4, 1.2], yaw: 1.5708}
  # office_04
  - {id: o04_desk_a, room: office_04, type: desk, center: [15.9, 11.59], size: [1.6, 0.8, 0.72], yaw: 0}
  - {id: o04_chair_a, room: office_04, type: chair, center: [15.9, 10.85], size: [0.5, 0.5, 0.9], yaw: 3.14159}
  - {id: o04_table, room: office_04, type: table, center: [16.1, 8.9], size: [0.8, 0.8, 0.72], yaw: 0}
  - {id: o04_chair_v1, room: office_04, type: chair, center: [15.45, 8.9], size: [0.45, 0.45, 0.9], yaw: 1.5708}
  - {id: o04_chair_v2, room: office_04, type: chair, center: [16.75, 8.9], size: [0.45, 0.45, 0.9], yaw: -1.5708}
  - {id: o04_bookcase, room: office_04, type: bookcase, center: [17.8, 9], size: [0.8, 0.38, 1.9], yaw: -1.5708}
  - {id: o04_shelf, room: office_04, type: shelf, center: [13.71, 9.3], size: [0.8, 0.4, 1.2], yaw: 1.5708}
  # office_05
  - {id: o05_desk_a, room: office_05, type: desk, center: [19.15, 11.59], size: [1.6, 0.8, 0.72], yaw: 0}
  - {id: o05_chair_a, room: office_05, type: chair, center: [19.15, 10.85], size: [0.5, 0.5, 0.9], yaw: 3.14159}
  - {id: o05_desk_b, room: office_05, type: desk, center: [21.35, 11.59], size: [1.6, 0.8, 0.72], yaw: 0}
  - {id: o05_chair_b, room: office_05, type: chair, center: [21.35, 10.85], size: [0.5, 0.5, 0.9], yaw: 3.14159}
  - {id: o05_bookcase, room: office_05, type: bookcase, center: [22.3, 8.6], size: [0.8, 0.38, 1.9], yaw: -1.5708}
  - {id: o05_shelf, room: office_05, type: shelf, center: [18.21, 9.3], size: [0.8, 0.4, 1.2], yaw: 1.5708}
  # office_06
  - {id: o06_desk_a, room: office_06, type: desk, center: [24.9, 11.59], size: [1.6, 0.8, 0.72], yaw: 0}
  - {id: o06_chair_a, room: office_06, type: chair, center: [24.9, 10.85], size: [0.5, 0.5, 0.9], yaw: 3.14159}
  - {id: o06_table, room: office_06, type: table, center: [25.1, 8.9], size: [0.8, 0.8, 0.72], yaw: 0}
  - {id: o06_chair_v1, room: office_06, type: chair, center: [24.45, 8.9], size: [0.45, 0.45, 0.9], yaw: 1.5708}
  - {id: o06_chair_v2, room: office_06, type: chair, center: [25.75, 8.9], size: [0.45, 0.45, 0.9], yaw: -1.5708}
  - {id: o06_bookcase, room: office_06, type: bookcase, center: [26.8, 9], size: [0.8, 0.38, 1.9], yaw: -1.5708}
  - {id: o06_shelf, room: office_06, type: shelf, center: [22.71, 9.3], size: [0.8, 0.4, 1.2], yaw: 1.5708}
  # kitchen
  - {id: k_counter, room: kitchen, type: counter, center: [30, 11.69], size: [3.6, 0.6, 0.9], yaw: 0}
  - {id: k_cabinet, room: kitchen, type: cabinet, center: [32.69, 9.6], size: [1.2, 0.6, 0.9], yaw: -1.5708}
  - {id: k_table, room: kitchen, type: table, center: [29.8, 9.2], size: [1.2, 0.8, 0.75], yaw: 0}
  - {id: k_chair_s1, room: kitchen, type: chair, center: [29.45, 8.45], size: [0.45, 0.45, 0.9], yaw: 3.14159}
  - {id: k_chair_n1, room: kitchen, type: chair, center: [29.45, 9.95], size: [0.45, 0.45, 0.9], yaw: 0}
  - {id: k_chair_s2, room: kitchen, type: chair, center: [30.15, 8.45], size: [0.45, 0.45, 0.9], yaw: 3.14159}
  - {id: k_chair_n2, room: kitchen, type: chair, center: [30.15, 9.95], size: [0.45, 0.45, 0.9], yaw: 0}
  # office_07
  - {id: o07_desk_a, room: office_07, type: desk, center: [2.4, 0.41], size: [1.6, 0.8, 0.72], yaw: 3.14159}
  - {id: o07_chair_a, room: office_07, type: chair, center: [2.4, 1.15], size: [0.5, 0.5, 0.9], yaw: 0}
  - {id: o07_table, room: office_07, type: table, center: [2.6, 3.1], size: [0.8, 0.8, 0.72], yaw: 0}
  - {id: o07_chair_v1, room: office_07, type: chair, center: [1.95, 3.1], size: [0.45, 0.45, 0.9], yaw: 1.5708}
  - {id: o07_chair_v2, room: office_07, type: chair, center: [3.25, 3.1], size: [0.45, 0.45, 0.9], yaw: -1.5708}
  - {id: o07_bookcase, room: office_07, type: bookcase, center: [4.3, 3], size: [0.8, 0.38, 1.9], yaw: -1.5708}
  - {id: o07_shelf, room: office_07, type: shelf, center: [0.21, 2.7], size: [0.8, 0.4, 1.2], yaw: 1.5708}
  # office_08
  - {id: o08_desk_a, room: office_08, type: desk, center: [5.65, 0.41], size: [1.6, 0.8, 0.72], yaw: 3.14159}
  - {id: o08_chair_a, room: office_08, type: chair, center: [5.65, 1.15], size: [0.5, 0.5, 0.9], yaw: 0}
  - {id: o08_desk_b, room: office_08, type: desk, center: [7.85, 0.41], size: [1.6, 0.8, 0.72], yaw: 3.14159}
  - {id: o08_chair_b, room: office_08, type: chair, center: [7.85, 1.15], size: [0.5, 0.5, 0.9], yaw: 0}
  - {id: o08_bookcase, room: office_08, type: bookcase, center: [8.8, 3.4], size: [0.8, 0.38, 1.9], yaw: -1.5708}
  - {id: o08_shelf, room: office_08, type: shelf, center: [4.71, 2.7], size: [0.8, 0.4, 1.2], yaw: 1.5708}
  # office_09
  - {id: o09_desk_a, room: office_09, type: desk, center: [11.4, 0.41], size: [1.6, 0.8, 0.72], yaw: 3.14159}
  - {id: o09_chair_a, room: office_09, type: chair, center: [11.4, 1.15], size: [0.5, 0.5, 0.9], yaw: 0}
  - {id: o09_table, room: office_09, type: table, center: [11.6, 3.1], size: [0.8, 0.8, 0.72], yaw: 0}
  - {id: o09_chair_v1, room: office_09, type: chair, center: [10.95, 3.1], size: [0.45, 0.45, 0.9], yaw: 1.5708}
  - {id: o09_chair_v2, room: office_09, type: chair, center: [12.25, 3.1], size: [0.45, 0.45, 0.9], yaw: -1.5708}
  - {id: o09_bookcase, room: office_09, type: bookcase, center: [13.3, 3], size: [0.8, 0.38, 1.9], yaw: -1.5708}
  - {id: o09_shelf, room: office_09, type: shelf, center: [9.21, 2.7], size: [0.8, 0.4, 1.2], yaw: 1.5708}
  # meeting_room
  - {id: m_table, room: meeting_room, type: table, center: [16.5, 2.3], size: [3.2, 1.2, 0.74], yaw: 0}
  - {id: m_chair_s1, room: meeting_room, type: chair, center: [15.3, 1.3], size: [0.5, 0.5, 0.9], yaw: 3.14159}
  - {id: m_chair_n1, room: meeting_room, type: chair, center: [15.3, 3.3], size: [0.5, 0.5, 0.9], yaw: 0}
  - {id: m_chair_s2, room: meeting_room, type: chair, center: [16.1, 1.3], size: [0.5, 0.5, 0.9], yaw: 3.14159}
  - {id: m_chair_n2, room: meeting_room, type: chair, center: [16.1, 3.3], size: [0.5, 0.5, 0.9], yaw: 0}
  - {id: m_chair_s3, room: meeting_room, type: chair, center: [16.9, 1.3], size: [0.5, 0.5, 0.9], yaw: 3.14159}
  - {id: m_chair_n3, room: meeting_room, type: chair, center: [16.9, 3.3], size: [0.5, 0.5, 0.9], yaw: 0}
  - {id: m_chair_s4, room: meeting_room, type: chair, center: [17.7, 1.3], size: [0.5, 0.5, 0.9], yaw: 3.14159}
  - {id: m_chair_n4, room: meeting_room, type: chair, center: [17.7, 3.3], size: [0.5, 0.5, 0.9], yaw: 0}
  - {id: m_cabinet, room: meeting_room, type: cabinet, center: [19.24, 1.2], size: [1, 0.5, 0.8], yaw: -1.5708}
  # office_10
  - {id: o10_desk_a, room: office_10, type: desk, center: [20.65, 0.41], size: [1.6, 0.8, 0.72], yaw: 3.14159}
  - {id: o10_chair_a, room: office_10, type: chair, center: [20.65, 1.15], size: [0.5, 0.5, 0.9], yaw: 0}
  - {id: o10_desk_b, room: office_10, type: desk, center: [22.85, 0.41], size: [1.6, 0.8, 0.72], yaw: 3.14159}
  - {id: o10_chair_b, room: office_10, type: chair, center: [22.85, 1.15], size: [0.5, 0.5, 0.9], yaw: 0}
  - {id: o10_bookcase, room: office_10, type: bookcase, center: [23.8, 3.4], size: [0.8, 0.38, 1.9], yaw: -1.5708}
  - {id: o10_shelf, room: office_10, type: shelf, center: [19.71, 2.7], size: [0.8, 0.4, 1.2], yaw: 1.5708}
  # office_11
  - {id: o11_desk_a, room: office_11, type: desk, center: [26.4, 0.41], size: [1.6, 0.8, 0.72], yaw: 3.14159}
  - {id: o11_chair_a, room: office_11, type: chair, center: [26.4, 1.15], size: [0.5, 0.5, 0.9], yaw: 0}
  - {id: o11_table, room: office_11, type: table, center: [26.6, 3.1], size: [0.8, 0.8, 0.72], yaw: 0}
  - {id: o11_chair_v1, room: office_11, type: chair, center: [25.95, 3.1], size: [0.45, 0.45, 0.9], yaw: 1.5708}
  - {id: o11_chair_v2, room: office_11, type: chair, center: [27.25, 3.1], size: [0.45, 0.45, 0.9], yaw: -1.5708}
  - {id: o11_bookcase, room: office_11, type: bookcase, center: [28.3, 3], size: [0.8, 0.38, 1.9], yaw: -1.5708}
  - {id: o11_shelf, room: office_11, type: shelf, center: [24.21, 2.7], size: [0.8, 0.4, 1.2], yaw: 1.5708}
  # office_12
  - {id: o12_desk_a, room: office_12, type: desk, center: [29.65, 0.41], size: [1.6, 0.8, 0.72], yaw: 3.14159}
  - {id: o12_chair_a, room: office_12, type: chair, center: [29.65, 1.15], size: [0.5, 0.5, 0.9], yaw: 0}
  - {id: o12_desk_b, room: office_12, type: desk, center: [31.85, 0.41], size: [1.6, 0.8, 0.72], yaw: 3.14159}
  - {id: o12_chair_b, room: office_12, type: chair, center: [31.85, 1.15], size: [0.5, 0.5, 0.9], yaw: 0}
  - {id: o12_bookcase, room: office_12, type: bookcase, center: [32.8, 3.4], size: [0.8, 0.38, 1.9], yaw: -1.5708}
  - {id: o12_shelf, room: office_12, type: shelf, center: [28.71, 2.7], size: [0.8, 0.4, 1.2], yaw: 1.5708}

objects:  # landmarks and distractors; 'on' + offset in the furniture frame, or a free position
  - {id: o01_monitor_a, label: monitor, on: o01_desk_a, offset: [0, 0.12]}
  - {id: o01_keyboard_a, label: keyboard, on: o01_desk_a, offset: [0, -0.2]}
  - {id: o01_monitor_b, label: monitor, on: o01_desk_b, offset: [0, 0.12]}
  - {id: o01_keyboard_b, label: keyboard, on: o01_desk_b, offset: [0, -0.2]}
  - {id: o01_phone, label: telephone, on: o01_desk_a, offset: [0.6, 0.1]}
  - {id: o01_bin, label: trash_bin, position: [2.25, 11.8]}
  - {id: o01_book_1, label: book, on: o01_bookcase, level: 1, offset: [-0.25, 0]}
  - {id: o01_book_2, label: book, on: o01_bookcase, level: 1, offset: [-0.2, 0]}
  - {id: o01_binder_1, label: binder, on: o01_bookcase, level: 2, offset: [0.2, 0]}
  - {id: o01_book_3, label: book, on: o01_bookcase, level: 3, offset: [0.1, 0]}
  - {id: o01_binder_2, label: binder, on: o01_shelf, level: 0, offset: [0.2, 0]}
  - {id: o01_plant, label: plant, position: [4.2, 7.3]}
  - {id: o02_monitor_a, label: monitor, on: o02_desk_a, offset: [0, 0.12]}
  - {id: o02_keyboard_a, label: keyboard, on: o02_desk_a, offset: [0, -0.2]}
  - {id: o02_laptop, label: laptop, on: o02_desk_a, offset: [-0.5, 0]}
  - {id: o02_bin, label: trash_bin, position: [8, 11.8]}
  - {id: o02_book_1, label: book, on: o02_bookcase, level: 1, offset: [-0.25, 0]}
  - {id: o02_book_2, label: book, on: o02_bookcase, level: 1, offset: [-0.2, 0]}
  - {id: o02_binder_1, label: binder, on: o02_bookcase, level: 2, offset: [0.2, 0]}
  - {id: o02_book_3, label: book, on: o02_bookcase, level: 3, offset: [0.1, 0]}
  - {id: o02_binder_2, label: binder, on: o02_shelf, level: 0, offset: [0.2, 0]}
  - {id: o03_monitor_a, label: monitor, on: o03_desk_a, offset: [0, 0.12]}
  - {id: o03_keyboard_a, label: keyboard, on: o03_desk_a, offset: [0, -0.2]}
  - {id: o03_monitor_b, label: monitor, on: o03_desk_b, offset: [0, 0.12]}
  - {id: o03_keyboard_b, label: keyboard, on: o03_desk_b, offset: [0, -0.2]}
  - {id: o03_phone, label: telephone, on: o03_desk_a, offset: [0.6, 0.1]}
  - {id: o03_bin, label: trash_bin, position: [11.25, 11.8]}
  - {id: o03_book_1, label: book, on: o03_bookcase, level: 1, offset: [-0.25, 0]}
  - {id: o03_book_2, label: book, on: o03_bookcase, level: 1, offset: [-0.2, 0]}
  - {id: o03_binder_1, label: binder, on: o03_bookcase, level: 2, offset: [0.2, 0]}
  - {id: o03_book_3, label: book, on: o03_bookcase, level: 3, offset: [0.1, 0]}
  - {id: o03_binder_2, label: binder, on: o03_shelf, level: 0, offset: [0.2, 0]}
  - {id: o04_monitor_a, label: monitor, on: o04_desk_a, offset: [0, 0.12]}
  - {id: o04_keyboard_a, label: keyboard, on: o04_desk_a, offset: [0, -0.2]}
  - {id: o04_laptop, label: laptop, on: o04_desk_a, offset: [-0.5, 0]}
  - {id: o04_bin, label: trash_bin, position: [17, 11.8]}
  - {id: o04_book_1, label: book, on: o04_bookcase, level: 1, offset: [-0.25, 0]}
  - {id: o04_book_2, label: book, on: o04_bookcase, level: 1, offset: [-0.2, 0]}
  - {id: o04_binder_1, label: binder, on: o04_bookcase, level: 2, offset: [0.2, 0]}
  - {id: o04_book_3, label: book, on: o04_bookcase, level: 3, offset: [0.1, 0]}
  - {id: o04_binder_2, label: binder, on: o04_shelf, level: 0, offset: [0.2, 0]}
  - {id: o04_plant, label: plant, position: [17.7, 7.3]}
  - {id: o05_monitor_a, label: monitor, on: o05_desk_a, offset: [0, 0.12]}
  - {id: o05_keyboard_a, label: keyboard, on: o05_desk_a, offset: [0, -0.2]}
  - {id: o05_monitor_b, label: monitor, on: o05_desk_b, offset: [0, 0.12]}
  - {id: o05_keyboard_b, label: keyboard, on: o05_desk_b, offset: [0, -0.2]}
  - {id: o05_phone, label: telephone, on: o05_desk_a, offset: [0.6, 0.1]}
  - {id: o05_bin, label: trash_bin, position: [20.25, 11.8]}
  - {id: o05_book_1, label: book, on: o05_bookcase, level: 1, offset: [-0.25, 0]}
  - {id: o05_book_2, label: book, on: o05_bookcase, level: 1, offset: [-0.2, 0]}
  - {id: o05_binder_1, label: binder, on: o05_bookcase, level: 2, offset: [0.2, 0]}
  - {id: o05_book_3, label: book, on: o05_bookcase, level: 3, offset: [0.1, 0]}
  - {id: o05_binder_2, label: binder, on: o05_shelf, level: 0, offset: [0.2, 0]}
  - {id: o06_monitor_a, label: monitor, on: o06_desk_a, offset: [0, 0.12]}
  - {id: o06_keyboard_a, label: keyboard, on: o06_desk_a, offset: [0, -0.2]}
  - {id: o06_laptop, label: laptop, on: o06_desk_a, offset: [-0.5, 0]}
  - {id: o06_bin, label: trash_bin, position: [26, 11.8]}
  - {id: o06_book_1, label: book, on: o06_bookcase, level: 1, offset: [-0.25, 0]}
  - {id: o06_book_2, label: book, on: o06_bookcase, level: 1, offset: [-0.2, 0]}
  - {id: o06_binder_1, label: binder, on: o06_bookcase, level: 2, offset: [0.2, 0]}
  - {id: o06_book_3, label: book, on: o06_bookcase, level: 3, offset: [0.1, 0]}
  - {id: o06_binder_2, label: binder, on: o06_shelf, level: 0, offset: [0.2, 0]}
  - {id: o07_monitor_a, label: monitor, on: o07_desk_a, offset: [0, 0.12]}
  - {id: o07_keyboard_a, label: keyboard, on: o07_desk_a, offset: [0, -0.2]}
  - {id: o07_laptop, label: laptop, on: o07_desk_a, offset: [-0.5, 0]}
  - {id: o07_bin, label: trash_bin, position: [3.5, 0.2]}
  - {id: o07_book_1, label: book, on: o07_bookcase, level: 1, offset: [-0.25, 0]}
  - {id: o07_book_2, label: book, on: o07_bookcase, level: 1, offset: [-0.2, 0]}
  - {id: o07_binder_1, label: binder, on: o07_bookcase, level: 2, offset: [0.2, 0]}
  - {id: o07_book_3, label: book, on: o07_bookcase, level: 3, offset: [0.1, 0]}
  - {id: o07_binder_2, label: binder, on: o07_shelf, level: 0, offset: [0.2, 0]}
  - {id: o08_monitor_a, label: monitor, on: o08_desk_a, offset: [0, 0.12]}
  - {id: o08_keyboard_a, label: keyboard, on: o08_desk_a, offset: [0, -0.2]}
  - {id: o08_monitor_b, label: monitor, on: o08_desk_b, offset: [0, 0.12]}
  - {id: o08_keyboard_b, label: keyboard, on: o08_desk_b, offset: [0, -0.2]}
  - {id: o08_phone, label: telephone, on: o08_desk_a, offset: [0.6, 0.1]}
  - {id: o08_bin, label: trash_bin, position: [6.75, 0.2]}
  - {id: o08_book_1, label: book, on: o08_bookcase, level: 1, offset: [-0.25, 0]}
  - {id: o08_book_2, label: book, on: o08_bookcase, level: 1, offset: [-0.2, 0]}
  - {id: o08_binder_1, label: binder, on: o08_bookcase, level: 2, offset: [0.2, 0]}
  - {id: o08_book_3, label: book, on: o08_bookcase, level: 3, offset: [0.1, 0]}
  - {id: o08_binder_2, label: binder, on: o08_shelf, level: 0, offset: [0.2, 0]}
  - {id: o09_monitor_a, label: monitor, on: o09_desk_a, offset: [0, 0.12]}
  - {id: o09_keyboard_a, label: keyboard, on: o09_desk_a, offset: [0, -0.2]}
  - {id: o09_laptop, label: laptop, on: o09_desk_a, offset: [-0.5, 0]}
  - {id: o09_bin, label: trash_bin, position: [12.5, 0.2]}
  - {id: o09_book_1, label: book, on: o09_bookcase, level: 1, offset: [-0.25, 0]}
  - {id: o09_book_2, label: book, on: o09_bookcase, level: 1, offset: [-0.2, 0]}
  - {id: o09_binder_1, label: binder, on: o09_bookcase, level: 2, offset: [0.2, 0]}
  - {id: o09_book_3, label: book, on: o09_bookcase, level: 3, offset: [0.1, 0]}
  - {id: o09_binder_2, label: binder, on: o09_shelf, level: 0, offset: [0.2, 0]}
  - {id: o09_plant, label: plant, position: [13.2, 4.7]}
  - {id: o10_monitor_a, label: monitor, on: o10_desk_a, offset: [0, 0.12]}
  - {id: o10_keyboard_a, label: keyboard, on: o10_desk_a, offset: [0, -0.2]}
  - {id: o10_monitor_b, label: monitor, on: o10_desk_b, offset: [0, 0.12]}
  - {id: o10_keyboard_b, label: keyboard, on: o10_desk_b, offset: [0, -0.2]}
  - {id: o10_phone, label: telephone, on: o10_desk_a, offset: [0.6, 0.1]}
  - {id: o10_bin, label: trash_bin, position: [21.75, 0.2]}
  - {id: o10_book_1, label: book, on: o10_bookcase, level: 1, offset: [-0.25, 0]}
  - {id: o10_book_2, label: book, on: o10_bookcase, level: 1, offset: [-0.2, 0]}
  - {id: o10_binder_1, label: binder, on: o10_bookcase, level: 2, offset: [0.2, 0]}
  - {id: o10_book_3, label: book, on: o10_bookcase, level: 3, offset: [0.1, 0]}
  - {id: o10_binder_2, label: binder, on: o10_shelf, level: 0, offset: [0.2, 0]}
  - {id: o11_monitor_a, label: monitor, on: o11_desk_a, offset: [0, 0.12]}
  - {id: o11_keyboard_a, label: keyboard, on: o11_desk_a, offset: [0, -0.2]}
  - {id: o11_laptop, label: laptop, on: o11_desk_a, offset: [-0.5, 0]}
  - {id: o11_bin, label: trash_bin, position: [27.5, 0.2]}
  - {id: o11_book_1, label: book, on: o11_bookcase, level: 1, offset: [-0.25, 0]}
  - {id: o11_book_2, label: book, on: o11_bookcase, level: 1, offset: [-0.2, 0]}
  - {id: o11_binder_1, label: binder, on: o11_bookcase, level: 2, offset: [0.2, 0]}
  - {id: o11_book_3, label: book, on: o11_bookcase, level: 3, offset: [0.1, 0]}
  - {id: o11_binder_2, label: binder, on: o11_shelf, level: 0, offset: [0.2, 0]}
  - {id: o12_monitor_a, label: monitor, on: o12_desk_a, offset: [0, 0.12]}
  - {id: o12_keyboard_a, label: keyboard, on: o12_desk_a, offset: [0, -0.2]}
  - {id: o12_monitor_b, label: monitor, on: o12_desk_b, offset: [0, 0.12]}
  - {id: o12_keyboard_b, label: keyboard, on: o12_desk_b, offset: [0, -0.2]}
  - {id: o12_phone, label: telephone, on: o12_desk_a, offset: [0.6, 0.1]}
  - {id: o12_bin, label: trash_bin, position: [30.75, 0.2]}
  - {id: o12_book_1, label: book, on: o12_bookcase, level: 1, offset: [-0.25, 0]}
  - {id: o12_book_2, label: book, on: o12_bookcase, level: 1, offset: [-0.2, 0]}
  - {id: o12_binder_1, label: binder, on: o12_bookcase, level: 2, offset: [0.2, 0]}
  - {id: o12_book_3, label: book, on: o12_bookcase, level: 3, offset: [0.1, 0]}
  - {id: o12_binder_2, label: binder, on: o12_shelf, level: 0, offset: [0.2, 0]}
  - {id: o12_plant, label: plant, position: [32.7, 4.7]}
  - {id: k_coffee_machine, label: coffee_machine, on: k_counter, offset: [-1.3, 0.05]}
  - {id: k_kettle, label: kettle, on: k_counter, offset: [-0.7, 0.05]}
  - {id: k_sink, label: sink, on: k_counter, offset: [0.4, 0]}
  - {id: k_microwave, label: microwave, on: k_counter, offset: [1.35, 0.05]}
  - {id: k_fridge, label: fridge, position: [32.6, 11.6]}
  - {id: k_bin, label: trash_bin, position: [27.25, 11.2]}
  - {id: m_projector, label: projector, on: m_table, offset: [0, 0]}
  - {id: m_whiteboard, label: whiteboard, position: [13.53, 2.3, 0.9], yaw: 1.5708}
  - {id: m_phone, label: telephone, on: m_cabinet, offset: [0, 0]}
  - {id: m_plant, label: plant, position: [13.85, 0.35]}
  - {id: c_plant, label: plant, position: [32.7, 5.3]}

robot: {start: [1.0, 6.0, 0.0]}  # west end of the corridor, facing east
