# Google Benchmark binaries: run by hand, never as timed tests.
