"""Simulation: scenario files, the reduced-model (LIPM) loop, recordings and metrics."""
