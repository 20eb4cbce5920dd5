# Engine benchmarks: step_benchmark (step + obs over N x threads, obs encoding alone) and layout_benchmark.
gridppo_benchmark(step_benchmark gridppo::engine TBB::tbb)
gridppo_benchmark(layout_benchmark gridppo::engine)
