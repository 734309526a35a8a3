"""pptutor.book."""
