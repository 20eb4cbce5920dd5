# ppo-side pipeline benchmarks: trajectory buffer throughput (producers -> ring -> one consumer).
gridppo_benchmark(trajectory_buffer_benchmark gridppo::engine)
