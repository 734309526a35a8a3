"""pptutor.planning."""
