format: handkin-model/1
side: left
subject: s01
hand:
  q_seg_imu: [1, 0, 0, 0]
fingers:
  index:
    root_centre_mm: [-8.0, 62.0, -12.0]
    segments:
      proximal: {next_centre_mm: [-1.2, 44.6, 0.4], q_seg_imu: [1, 0, 0, 0], p_seg_imu_mm: [6.5, 22.0, 0.0]}
      medial: {next_centre_mm: [0, 25.0, 0], q_seg_imu: [0.7071067811865476, 0, 0, 0.7071067811865476], p_seg_imu_mm: [6.0, 12.0, 0.0]}
      distal: {next_centre_mm: [0, 20.0, 0], q_seg_imu: [1, 0, 0, 0], p_seg_imu_mm: [5.0, 10.0, 0.0]}
    joints:
      mcp: {q_neutral: [1, 0, 0, 0]}
      pip: {q_neutral: [0.9961946980917455, 0.08715574274765817, 0, 0]}
      dip: {q_neutral: [1, 0, 0, 0]}
intrinsics:
  hand:
    gyr_bias_rad_s: [0.001, -0.002, 0.0005]
    acc_bias_m_s2: [0.01, 0, -0.02]
    mag_hard_iron_ut: [3.0, -1.5, 0.25]
    mag_soft_iron: [[1.02, 0.01, 0], [0.01, 0.98, 0], [0, 0, 1]]
  index_proximal:
    acc_bias_m_s2: [0.02, 0.01, 0]
    gyr_scale_misalignment: [[0.99, 0.004, -0.007], [0.001, 1.012, 0.003], [-0.005, 0.006, 1.003]]
    acc_scale_misalignment: [[1.004, -0.003, 0.002], [0, 0.998, -0.0045], [0.007, 0.001, 1.006]]
  index_distal: {}
imu_noise:
  gyroscope_noise_density: 1.7e-4
  gyroscope_random_walk: 1.9e-5
  accelerometer_noise_density: 2.0e-3
  accelerometer_random_walk: 3.0e-3
uncertainty:
  hand:
    q_seg_imu_deg: [0.5, 0.5, 0.5]
  fingers:
    index:
      root_centre_mm: [1.0, 1.5, 2.0]
      segments:
        proximal: {next_centre_mm: [0.3, 0.4, 0.5], q_seg_imu_deg: [1, 1, 1], p_seg_imu_mm: [0.2, 0.2, 0.2]}
      joints:
        pip: {q_neutral_deg: [0.5, 0.5, 0.5]}
fit:
  method: "functional"
  inputs: ["s01/calibration", "s01/free"]
  residual_rms: 0.012
  solver_summary: "CONVERGENCE, 14 iterations"
  verdicts:
    - {parameter: "index.proximal.p_seg_imu_mm", verdict: identified}
    - {parameter: "index.distal.p_seg_imu_mm", verdict: weak, reason: "little motion"}
    - {parameter: "index.dip.q_neutral", verdict: not_excited}
