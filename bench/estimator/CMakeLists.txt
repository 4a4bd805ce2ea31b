# Estimator speed (Google Benchmark) and the accuracy study on the simulator (docs/estimator.md).
handkin_add_bench(bench_estimator SOURCES bench_estimator.cpp
  DEPS handkin::estimator handkin::sim handkin::io handkin::model)
handkin_add_bench(estimator_accuracy SOURCES estimator_accuracy.cpp
  DEPS handkin::eval handkin::estimator handkin::sim handkin::io handkin::model)
handkin_add_bench(long_run SOURCES long_run.cpp
  DEPS handkin::estimator handkin::sim handkin::io handkin::model)
