# ppo-side benchmarks: trajectory buffer throughput (producers -> ring -> one consumer), elliptical bonus.
gridppo_benchmark(trajectory_buffer_benchmark gridppo::engine)
# The elliptical bonus's per-step cost (Sherman-Morrison on the value trunk's features).
gridppo_benchmark(elliptical_bonus_benchmark gridppo::ppo)
