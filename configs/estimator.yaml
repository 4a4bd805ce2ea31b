# Tunables of `handkin run` (the online estimator). Pass another file with --config.
# Every key is required; units are in the key names. "Table 1" is paper Table 1 (Kortier et al.
# 2014); where the paper gives no value the choice is handkin's, explained in docs/estimator.md.
format: handkin-estimator/1

# Gyroscope full scale for recordings whose recording.yaml has no gyr_range_dps, deg/s
# (the paper's LSM330DLC, 2000 deg/s; <= 0: no clipping detection).
default_gyr_range_dps: 2000

# A sensor whose gyroscope has delivered no sample for longer than this is silent: its finger
# (the hand IMU: the hand filter and every finger) restarts and re-initialises when all its
# sensors are back; a gap of all sensors longer than this restarts every filter, s (> 0;
# 20 samples at 200 Hz; docs/estimator.md "Faults").
sensor_timeout_s: 0.1

finger:   # one relative-orientation filter per finger and thumb (estimator/.../finger_filter.h)
  gyr_noise_rad_s_sqrt_hz: 5.0e-4       # Table 1 e_omega (5e-4), read as a density; LSM330DLC datasheet 0.03 dps/sqrt(Hz)
  gyr_bias_rw_rad_s2_sqrt_hz: 1.0e-4    # Table 1 e_b (1e-4), read as the bias random-walk density
  gyr_motion_noise_rad_sqrt_rad: 0.005  # rotation variance k^2 |theta| per step for the gyroscope's scale/misalignment errors (handkin; chosen on simulated flat_repeat/mold_repeat/rapid, docs/estimator.md)
  calibrated_motion_noise_rad_sqrt_rad: 0.0025  # the same k for a sensor whose gyroscope the model calibrates (gyr_scale_misalignment in its intrinsics): left are the calibration's error and the IMU turning on its segment (handkin; chosen among 0/0.001/0.0025/0.005/0.0075 on the study with truth.yaml's matrices, docs/estimator.md "Bench-calibrated chips"), rad/sqrt(rad) (>= 0; 0: no motion noise)
  magfree_thumb_motion_noise_rad_sqrt_rad: 0.01  # the same k for the thumb without a magnetometer pair (use_magnetometer false or none seen yet): its CMC is free, so only the accelerometer pairs, as the hand tilts, correct its heading then; the fingers keep the value above (handkin; chosen among 0.005/0.0075/0.01/0.015/0.02 on the magnetometer-free study, then 0.01 against 0.015/0.02 with truth.yaml's functional centres, docs/estimator.md), rad/sqrt(rad) (>= 0; 0: no motion noise)
  acc_noise_m_s2: 4.0e-2                # Table 1 e_a (4e-2 m/s^2), 1-sigma of one sample
  acc_gate_m_s2: 1.0                    # eq. 27 epsilon_a for accelerometer pairs (paper: no value), m/s^2
  acc_gyr_gate_rad_s: 20.0              # eq. 28 epsilon_b (paper: no value); loose because the lever arms are compensated, rad/s
  acc_gate_weight: 1.0                  # sigma added per m/s^2 of magnitude mismatch (eq. 27 "covariance scales with the error")
  acc_lever_arm: true                   # move both specific forces to the joint centre (tangential + centripetal terms)
  acc_dynamic_weight: 1.0               # sigma added per m/s^2 of the removed lever-arm acceleration (handkin; chosen among 0/0.3/1 on simulated rapid, docs/estimator.md)
  acc_direction_sigma_rad: 0.0175       # direction error of each accelerometer (misalignment, scale; fixed, so no average removes it): adds 2 (sigma |f|)^2 per axis to a pair (handkin; chosen among 0/0.0087/0.0175/0.035 on seeds 1-5, docs/estimator.md), rad
  mag_noise_ut: 0.5                     # 1-sigma of one magnetometer sample, uT (Table 1's 1e-3 "mG" is not a plausible HMC5983 noise; ~0.2-0.5 uT is)
  mag_gate_ut: 2.0                      # eq. 27 epsilon_a for the magnetometer pair, uT
  mag_dip_gate_deg: 5.0                 # max difference of the dip angles at hand and fingertip, deg (handkin)
  mag_dip_acc_tol_m_s2: 0.5             # the dip gate applies only when both |acc| are within this of g, m/s^2
  mag_innovation_gate: 16.3             # chi-square gate, 3 dof, 99.9 % (handkin); <= 0: off
  mag_gate_weight: 1.0                  # sigma added per uT of magnitude mismatch
  mag_reject_with_hand: true            # skip the pair while the hand filter finds the hand magnetometer disturbed (handkin; disturbance study)
  mag_reject_hold_s: 1.0                # ... and for this long after, s (0/1/3 s tried on the disturbance study)
  use_magnetometer: true                # false: magnetometer-free operation
  mcp_pro_sigma_deg: 10.0               # eq. 29-31, MCP no pronation (Table 1 e_gamma = 1e-5 deg makes the constraint rigid and fights the real joints; 10 deg with the motion noise, docs/estimator.md)
  ip_abd_sigma_deg: 10.0                # eq. 32, PIP/DIP/IP no abduction (Table 1 e_beta = 1e-5 deg, relaxed likewise)
  ip_pro_sigma_deg: 10.0                # eq. 32, PIP/DIP/IP no pronation
  cmc_pro_sigma_deg: 0.0                # thumb CMC pronation prior, deg (<= 0: off; off: with the hand level it was nearly the only heading information of the metacarpal and its small bias on the simulated CMC turned into 10-20 deg of CMC abduction, docs/estimator.md)
  mcp_abd_sigma_deg: 10.0               # weak prior abduction = 0 at the finger and thumb MCP (handkin; the paper leaves it free; chosen among 10/20 on simulated seeds 1-5, docs/estimator.md), deg (<= 0: off)
  magfree_abd_sigma_deg: 17.5           # the same for a finger without a magnetometer pair (chosen among 2/5/10/20 on the magnetometer-free study, among 0/5/10/15/20/40 with bench-calibrated chips: 10 pulled the index circles to +36 %, and among 15/17.5/20/25 with truth.yaml's functional centres: circles +17.5 / +19.3 / +22.1 / +29.8 % on seeds 1-5), deg (<= 0: off)
  mcp_abd_huber_deg: 10.0               # Huber threshold of both: beyond it the variance grows as sigma^2 |abd| / k (chosen among 5/10 on seeds 1-5, docs/estimator.md), deg (<= 0: off)
  constraint_sigma_per_flex: 1.0        # the pronation rows above (and the CMC's, when on) get the variance (this * flex)^2, flex the joint's flexion in rad: real joints pronate with the flexion (handkin), rad per rad (>= 0; 0: off). 1.0 (among 0/0.5/1/2): mold_repeat 1.40 -> 0.95 deg with bench-calibrated chips, 2.37 -> 2.09 deg without, flat_repeat, flexion and pinch better, rapid -5 points (docs/estimator.md "Bench-calibrated chips")
  rest_gyr_rad_s: 0.05                  # zero-rate update when the hand filter says rest and every finger |gyr - b| < this, rad/s (<= 0: off; the hand filter's rest_gyr_rad_s)
  rest_min_s: 0.2                       # ... for this long, s (about the hand filter's rest_min_s)
  rest_rate_sigma_rad_s: 0.02           # 1-sigma of one zero-rate sample, rad/s (white noise of one 200 Hz sample 0.007 rad/s, plus the motion a resting hand may still have)
  constraints_every_instant: false      # constraints at 100 Hz (the accelerometer instants); true: at 200 Hz (paper: every iteration)
  joseph_form: false                    # false: P - K S K^T symmetrised (a third of the cost); true: Joseph form
  init_angle_sigma_deg: 5.0             # initial 1-sigma of each relative rotation error, deg
  init_bias_sigma_rad_s: 0.02           # initial 1-sigma of each gyroscope bias, rad/s
  clip_margin: 0.02                     # a gyroscope sample clips at (1 - margin) of the range (-)
  clip_rate_noise_rad_s_sqrt_hz: 3.0    # rate noise assumed while a gyroscope clips, rad/s/sqrt(Hz)
  max_dt_s: 0.1                         # longest step integrated at once, s

hand:     # the absolute hand filter (estimator/include/handkin/estimator/hand_filter.h documents each
          # value and its unit; defaults tuned on BROAD by the hand filter, docs/hand_filter.md)
  gravity_m_s2: 9.81
  init_window_s: 1.0
  init_tilt_sigma_rad: 0.05
  init_heading_sigma_rad: 0.2
  init_bias_sigma_rad_s: 0.01
  gyr_noise_rad_s_sqrt_hz: 0.0075
  gyr_bias_rw_rad_s2_sqrt_hz: 1.25e-5
  max_dt_s: 0.1
  acc_noise_rad: 0.0
  acc_gate_m_s2: 48.0
  acc_norm_inflation: 0.125
  acc_rest_noise_rad: 0.0133
  acc_noise_m_s2_sqrt_hz: 6.6e-4
  vel_aid_sigma_m_s: 0.167
  vel_aid_tau_s: 20.0
  zupt_sigma_m_s: 0.0013
  mag_heading_noise_rad: 2.4
  mag_norm_gate_rel: 0.1
  mag_dip_gate_rad: 0.4
  mag_gate_inflation: 0.56
  mag_min_horizontal_ut: 5.0
  mag_new_reference_s: 20.0
  mag_reference_tau_s: 2.0
  mag_skip_held: true
  rest_gyr_rad_s: 0.05
  rest_acc_dev_m_s2: 0.4
  rest_acc_norm_m_s2: 0.5
  rest_acc_lowpass_tau_s: 0.5
  rest_min_s: 0.1875
  rest_bias_noise_rad_s: 1.6e-4
  position_valid_s: 3.0
