# tests that run each example (added with the examples)
