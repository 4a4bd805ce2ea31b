format: handkin-recording/1
side: left
protocol: calibration
subject: sim-s1
description: "simulated: handkin simulate --protocol calibration --seed 1 --side left --fingers thumb,index --duration-s 30"
gyr_range_dps: 2000
acc_range_g: 16
phases:
  - {label: flat, start_s: 0, end_s: 6}
  - {label: flex, start_s: 8, end_s: 12.589876462211034}
  - {label: free, start_s: 12.589876462211034, end_s: 25.81250440675511}
  - {label: contact, start_s: 18.112504406755107, end_s: 19.112504406755107}
  - {label: flat, start_s: 27.61250440675511, end_s: 30}
