"""Plots: each reads a result object (plain arrays) and never calls the dynamics."""
