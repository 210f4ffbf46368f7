# Place-property classifiers (paper §VI-B): one-vs-rest SVMs per property with Platt
# calibration. GENERATED FILE - do not edit; offboard/place_properties/README.md says how to
# regenerate it (the command is in `generated_by`).
format: avs_place_classifiers_v1
generated_by: "avs-train-place-classifiers --out offboard/place_properties/models --worlds 40 --seed 1 --calibration-worlds 10 --eval-worlds 10 --eval-seed 1001 --places-per-room 4 --views-per-place 3 --cv-folds 3 --floor 0.01"
training_seeds: {first: 1, count: 40}
probability_floor: 0.01
properties:
  shape:
    classes: [elongated, rectangular, square, irregular]
    feature_kind: scan_features_v1
    feature_names: [coverage_fraction, open_fraction, range_mean_m, range_std_m, range_max_hit_m, area_m2, perimeter_m, compactness, eccentricity, major_extent_m, minor_extent_m, convexity, rectangle_aspect, centroid_offset_m, clutter_ratio, roughness_m, jumps_per_turn]
    kernel: rbf
    c: 1
    gamma: 0.03
    feature_mean: [0.7960901988636399, 0.04054230861095391, 2.2394995888365963, 1.2355763521065193, 4.985038414761108, 17.987513517283617, 34.600217021328994, 0.24368817544969537, 0.7998445404168456, 6.539737310627267, 3.5089858873884223, 0.674362283089247, 1.704244143831712, 1.4839840440630365, 0.9698227131790099, 0.06367926740903335, 18.823821516101034]
    feature_scale: [0.18154095149640137, 0.05503349919639044, 0.4885682541117833, 0.32331870221330833, 0.7719643483576629, 7.69796965563789, 15.393775493288722, 0.1264640516983493, 0.14173735271974186, 1.6434168283600588, 1.1105082180750803, 0.11316112629045288, 0.5627539067761134, 0.6361617743271962, 0.0335497128223621, 0.03985234195739058, 13.89043278655117]
    svm_file: shape_svm.yml.gz
    one_vs_rest:
      elongated: {trained: true, positives: 312, orientation: -1, platt_a: -1.1058359913320996, platt_b: 1.5287414363357161}
      rectangular: {trained: true, positives: 1768, orientation: -1, platt_a: -1.661788512217033, platt_b: 0.8873430753198543}
      square: {trained: true, positives: 1360, orientation: -1, platt_a: -1.7931488512940585, platt_b: 0.5927354156055151}
      irregular: {trained: true, positives: 80, orientation: -1, platt_a: -1.2884858202937992, platt_b: 1.0913643880047181}
  size:
    classes: [small, medium, large, very_large]
    feature_kind: scan_features_v1
    feature_names: [coverage_fraction, open_fraction, range_mean_m, range_std_m, range_max_hit_m, area_m2, perimeter_m, compactness, eccentricity, major_extent_m, minor_extent_m, convexity, rectangle_aspect, centroid_offset_m, clutter_ratio, roughness_m, jumps_per_turn]
    kernel: rbf
    c: 0.3
    gamma: 0.01
    feature_mean: [0.7960901988636399, 0.04054230861095391, 2.2394995888365963, 1.2355763521065193, 4.985038414761108, 17.987513517283617, 34.600217021328994, 0.24368817544969537, 0.7998445404168456, 6.539737310627267, 3.5089858873884223, 0.674362283089247, 1.704244143831712, 1.4839840440630365, 0.9698227131790099, 0.06367926740903335, 18.823821516101034]
    feature_scale: [0.18154095149640137, 0.05503349919639044, 0.4885682541117833, 0.32331870221330833, 0.7719643483576629, 7.69796965563789, 15.393775493288722, 0.1264640516983493, 0.14173735271974186, 1.6434168283600588, 1.1105082180750803, 0.11316112629045288, 0.5627539067761134, 0.6361617743271962, 0.0335497128223621, 0.03985234195739058, 13.89043278655117]
    svm_file: size_svm.yml.gz
    one_vs_rest:
      small: {trained: true, positives: 80, orientation: -1, platt_a: -1.6136022546906774, platt_b: 0.649912426609958}
      medium: {trained: true, positives: 2848, orientation: -1, platt_a: -1.3903777519865768, platt_b: 1.3133724781432892}
      large: {trained: true, positives: 440, orientation: -1, platt_a: -0.99956790288877, platt_b: 1.4320501308927889}
      very_large: {trained: true, positives: 152, orientation: -1, platt_a: -2.0039719813972137, platt_b: 1.916801266525707}
  appearance:
    classes: [corridor_like, office_like, kitchen_like, meeting_room_like, printer_room_like, restroom_like, storage_like]
    feature_kind: hsv_grad_hist_v1
    feature_names: [d0, d1, d2, d3, d4, d5, d6, d7, d8, d9, d10, d11, d12, d13, d14, d15, d16, d17, d18, d19, d20, d21, d22, d23, d24, d25, d26, d27, d28, d29, d30, d31, d32, d33, d34, d35, d36, d37, d38, d39, d40, d41, d42, d43, d44, d45, d46, d47, d48, d49, d50, d51, d52, d53, d54, d55, d56, d57, d58, d59, d60, d61, d62, d63]
    kernel: chi2
    c: 10
    gamma: 0.3
    feature_mean: [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]
    feature_scale: [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1]
    svm_file: appearance_svm.yml.gz
    one_vs_rest:
      corridor_like: {trained: true, positives: 400, orientation: -1, platt_a: -1.3916526724187173, platt_b: 0.8378610564879296}
      office_like: {trained: true, positives: 1360, orientation: -1, platt_a: -1.942185505904858, platt_b: 1.5507673943157387}
      kitchen_like: {trained: true, positives: 352, orientation: -1, platt_a: -3.381836115649014, platt_b: 0.2875294753263249}
      meeting_room_like: {trained: true, positives: 352, orientation: -1, platt_a: -1.805845071763754, platt_b: 0.6474651941429164}
      printer_room_like: {trained: true, positives: 352, orientation: -1, platt_a: -1.4827157610805028, platt_b: 0.9182766003733064}
      restroom_like: {trained: true, positives: 352, orientation: -1, platt_a: -3.59911227768494, platt_b: 1.2173352482567246}
      storage_like: {trained: true, positives: 352, orientation: -1, platt_a: -1.795324738732042, platt_b: 0.6028755688022388}
