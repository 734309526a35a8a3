"""pptutor.geometry."""
