# nn benchmarks: forward+backward GFLOP/s of the actor-critic vs Eigen's own SGEMM, inference samples/s, optimizer
# step; and ppo's per-step VecNormalize, the other per-step cost of a one-env rollout next to batch-1 inference.
gridppo_benchmark(actor_critic_benchmark gridppo::nn)
gridppo_benchmark(vec_normalize_benchmark gridppo::ppo)
