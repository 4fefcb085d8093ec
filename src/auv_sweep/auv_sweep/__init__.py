"""Batch sweeps of seeded runs, mission evaluation, result tables and figures."""
