# nn benchmarks: forward+backward GFLOP/s of the actor-critic vs Eigen's own SGEMM, inference samples/s, optimizer
# step.
gridppo_benchmark(actor_critic_benchmark gridppo::nn)
