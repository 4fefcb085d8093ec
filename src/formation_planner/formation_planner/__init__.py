"""Target geometry, formation slots, mode machine and the planner node."""
