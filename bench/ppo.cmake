# ppo benchmarks: per-step VecNormalize (the other per-step cost of a one-env rollout next to batch-1 inference) and
# the elliptical bonus's per-step cost (Sherman-Morrison on the value trunk's features).
gridppo_benchmark(vec_normalize_benchmark gridppo::ppo)
gridppo_benchmark(elliptical_bonus_benchmark gridppo::ppo)
