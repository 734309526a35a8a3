"""pptutor.objects."""
