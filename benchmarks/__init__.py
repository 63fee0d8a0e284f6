"""Benchmarks: scripts that time the hot paths and print medians and ratios (``python -m benchmarks``)."""
