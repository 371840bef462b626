# Google Benchmark binaries: the step loop and its kernels at the paper's N = 8000 and beyond.
find_package(benchmark REQUIRED)
add_executable(chute_bench StepBenchmark.cpp BenchmarkStates.cpp AccumulationBaselines.cpp
                           ClusterPairCount.cpp FlatKernel.cpp MachineLimits.cpp)
target_link_libraries(chute_bench PRIVATE chute_app benchmark::benchmark chute_warnings)
