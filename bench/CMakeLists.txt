# Benchmarks (added by the benchmark work).
