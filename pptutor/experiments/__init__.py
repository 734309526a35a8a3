"""pptutor.experiments."""
