# Engine benchmarks: step_benchmark (step + obs over N x threads, obs encoding alone), layout_benchmark, the
# slot ring's throughput (producers -> ring -> one consumer), and the worker team's fork-join and two-thread ceiling.
gridppo_benchmark(step_benchmark gridppo::engine TBB::tbb)
gridppo_benchmark(layout_benchmark gridppo::engine)
gridppo_benchmark(slot_ring_benchmark gridppo::engine)
gridppo_benchmark(worker_team_benchmark gridppo::engine)
