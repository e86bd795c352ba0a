"""Plots and videos (matplotlib with the Agg backend: no display needed)."""
