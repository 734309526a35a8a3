"""pptutor.envs."""
