# nn benchmarks: forward+backward GFLOP/s of the actor-critic vs Eigen's own SGEMM, inference samples/s, optimizer
# step; the backward products against Eigen's at the network's shapes; each precision's peak multiply-adds.
gridppo_benchmark(actor_critic_benchmark gridppo::nn)
gridppo_benchmark(dense_backward_benchmark gridppo::nn)
gridppo_benchmark(precision_benchmark gridppo::engine)  # for engine/register_chains.h, header-only
