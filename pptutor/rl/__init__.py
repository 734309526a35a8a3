"""pptutor.rl."""
