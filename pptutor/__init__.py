"""pptutor."""
