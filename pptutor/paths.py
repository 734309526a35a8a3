"""Where the course keeps its files: the repository, assets, results and checkpoints.

Modules and notebooks use these names instead of spelling paths out
(``Path(__file__).parents[2] / "assets"`` or ``"../assets/results"``), so a
chapter reads ``load_results("pegs_tabular")`` and works from any folder::

    from pptutor.paths import RESULTS, load_results
    res = load_results("bottle_to_coaster")      # assets/results/bottle_to_coaster.json

The repository root is found from this file (an editable install, as
``environment.txt`` makes); ``PPTUTOR_ROOT`` overrides it.
"""
from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

__all__ = ["ROOT", "ASSETS", "RESULTS", "CHECKPOINTS", "URDF", "CHAPTERS", "SOLUTIONS", "EXERCISES",
           "results_path", "checkpoint_path", "load_results", "save_results"]


def _root() -> Path:
    env = os.environ.get("PPTUTOR_ROOT")
    return Path(env).resolve() if env else Path(__file__).resolve().parents[1]


ROOT: Path = _root()
ASSETS: Path = ROOT / "assets"
RESULTS: Path = ASSETS / "results"
CHECKPOINTS: Path = ASSETS / "checkpoints"
URDF: Path = ASSETS / "urdf"
CHAPTERS: Path = ROOT / "chapters"
SOLUTIONS: Path = ROOT / "solutions"
EXERCISES: Path = ROOT / "exercises"


def _stem(name: str, what: str) -> str:
    if not isinstance(name, str) or not name or "/" in name or "\\" in name or name.startswith("."):
        raise ValueError(f"{what} must be a plain file name such as 'pegs_tabular', got {name!r}")
    return name


def results_path(name: str, suffix: str = ".json", folder: Path | None = None) -> Path:
    """Path of result file ``name`` (without suffix) in ``folder`` (default :data:`RESULTS`)."""
    return Path(folder if folder is not None else RESULTS) / (_stem(name, "name") + suffix)


def checkpoint_path(name: str, suffix: str = ".pt", folder: Path | None = None) -> Path:
    """Path of checkpoint ``name`` (without suffix) in ``folder`` (default :data:`CHECKPOINTS`)."""
    return Path(folder if folder is not None else CHECKPOINTS) / (_stem(name, "name") + suffix)


def load_results(name: str, folder: Path | None = None) -> dict[str, Any]:
    """The JSON results ``name`` written by an experiment script (``assets/results/NAME.json``)."""
    path = results_path(name, ".json", folder)
    if not path.exists():
        raise FileNotFoundError(f"no stored results {path}; run the experiment that writes it "
                                f"(python -m pptutor.experiments.{name.split('_bench')[0]})")
    return json.loads(path.read_text())


def save_results(name: str, data: dict[str, Any], folder: Path | None = None) -> Path:
    """Write ``data`` as indented, key-sorted JSON to ``results_path(name)``; returns the path."""
    path = results_path(name, ".json", folder)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
    return path
