"""Benchmarks: scripts that time the hot paths and print medians and ratios (``python -m benchmarks``).

They time what a long-lived process runs — the designer's planning processes, sweep workers — so the
compiled kernels are loaded first (``GAIT_DESIGNER_KERNELS=numpy`` times the numpy reference kernels instead).
"""
from gait_designer.robots import preload_kernels

preload_kernels()
