# nn benchmarks: forward+backward GFLOP/s of the actor-critic vs Eigen's own SGEMM, inference samples/s, optimizer
# step; the backward products against Eigen's at the network's shapes.
gridppo_benchmark(actor_critic_benchmark gridppo::nn)
gridppo_benchmark(dense_backward_benchmark gridppo::nn)
