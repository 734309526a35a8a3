"""Deprecated location of chapter 06's episode runner: use :func:`pptutor.agents.pipeline.run_bottle_to_coaster`.

Kept only until chapter 06 imports the new module (tasks must not import agents).
"""
from pptutor.agents.pipeline import run_bottle_to_coaster  # noqa: F401
