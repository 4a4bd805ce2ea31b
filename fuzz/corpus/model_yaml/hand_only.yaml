format: handkin-model/1
side: right
hand:
  q_seg_imu: [1, 0, 0, 0]
