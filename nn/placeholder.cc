// Placeholder translation unit so the skeleton links before the first nn source lands; delete when nn has one.
