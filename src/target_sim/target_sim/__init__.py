"""Target motion models, sonar contact model and the target node."""
