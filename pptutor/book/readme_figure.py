"""Draw the README's picture: ``python -m pptutor.book.readme_figure``.

Writes ``assets/readme.png``: one novel polygon with two finger placements,
one antipodal and one not, and one stable and one unstable resting pose,
all drawn by :mod:`pptutor.viz.problem2d` from the library's geometry.
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from pptutor.geometry.antipodal import friction_half_angle, is_antipodal  # noqa: E402
from pptutor.viz.problem2d import contact_on_edge, draw_grasp, draw_placement, hull_face_normals, rest_on_face  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
#: A convex pentagon (m), counter-clockwise.
POLYGON = np.array([[0.0, 0.0], [0.08, 0.0], [0.088, 0.012], [0.03, 0.05], [-0.004, 0.02]])


def _contact_pairs():
    """Contact pairs on different edges, midpoints first."""
    ts = (0.5, 0.4, 0.6, 0.3, 0.7)
    n = len(POLYGON)
    return [((e1, t1), (e2, t2)) for t1 in ts for t2 in ts for e1 in range(n) for e2 in range(e1 + 1, n)]


def _antipodal(contacts, mu: float) -> bool:
    (p1, n1), (p2, n2) = (contact_on_edge(POLYGON, e, t) for e, t in contacts)
    return bool(is_antipodal(p1, n1, p2, n2, friction_half_angle(mu)))


def main(out: Path = ROOT / "assets" / "readme.png") -> Path:
    fig, axes = plt.subplots(1, 4, figsize=(12, 3))
    good = next(c for c in _contact_pairs() if _antipodal(c, mu=0.5))
    draw_grasp(POLYGON, good, mu=0.5, ax=axes[0])
    draw_grasp(POLYGON, ((0, 0.2), (2, 0.5)), mu=0.5, ax=axes[1])
    com = POLYGON.mean(axis=0)
    normals = hull_face_normals(POLYGON)
    verdicts = [rest_on_face(POLYGON, com, n).stable for n in normals]
    stable = normals[verdicts.index(True)]
    tipping = normals[verdicts.index(False)]
    draw_placement(POLYGON, com, stable, ax=axes[2])
    draw_placement(POLYGON, com, tipping, ax=axes[3])
    fig.tight_layout()
    fig.savefig(out, dpi=80, metadata={"Software": None})
    plt.close(fig)
    return out


if __name__ == "__main__":
    print(main())
