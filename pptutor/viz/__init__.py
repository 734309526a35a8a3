"""pptutor.viz."""
