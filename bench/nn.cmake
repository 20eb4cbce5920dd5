# nn benchmarks: forward+backward GFLOP/s of the actor-critic vs Eigen's own SGEMM, inference samples/s.
gridppo_benchmark(actor_critic_benchmark gridppo::nn)
