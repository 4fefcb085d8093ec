"""Scenarios, monolithic reference runner, metrics, recorder, player and analysis."""
