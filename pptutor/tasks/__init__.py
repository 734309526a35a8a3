"""pptutor.tasks."""
