"""Benchmarks of the pipeline: end-to-end trials in the simulated suite, the solver, reports."""
