"""pptutor.perception."""
