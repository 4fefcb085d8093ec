"""REMUS 100 3-DOF model, RK4 integrator, dynamics and sim-clock nodes."""
