"""pptutor.sim."""
