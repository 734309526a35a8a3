"""pptutor.hsa."""
