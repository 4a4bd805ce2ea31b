# Accuracy study of the calibration against the simulator's truth (docs/calibration.md).
handkin_add_bench(calib_study SOURCES calib_study.cpp DEPS handkin::calib handkin::sim handkin::io handkin::model)
handkin_add_bench(intrinsics_study SOURCES intrinsics_study.cpp DEPS handkin::calib handkin::estimator handkin::sim handkin::io handkin::model)
