format: handkin-chips/1
intrinsics:
  hand:
    gyr_scale_misalignment: [[0.99, 0.004, -0.007], [0.001, 1.012, 0.003], [-0.005, 0.006, 1.003]]
    acc_scale_misalignment: [[1.004, -0.003, 0.002], [0, 0.998, -0.0045], [0.007, 0.001, 1.006]]
  index_proximal:
    gyr_scale_misalignment: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
