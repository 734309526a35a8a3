"""pptutor.grasping."""
