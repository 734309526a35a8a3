"""pptutor.grading."""
