// Placeholder translation unit so the skeleton links before the first ppo source lands; delete when ppo has one.
