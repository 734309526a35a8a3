"""Draw the README's picture: ``python -m pptutor.book.readme_figure``.

Writes ``assets/readme.png``: one convex pentagon with two finger placements,
one antipodal and one not under the dissertation's 24-degree friction cone
(``REGRASP_CONE_HALF_ANGLE``), and one stable and one unstable resting pose,
drawn by :mod:`pptutor.viz.problem2d` from :mod:`pptutor.geometry.polygon2d`.
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from pptutor.geometry.antipodal import REGRASP_CONE_HALF_ANGLE  # noqa: E402
from pptutor.geometry.polygon2d import hull_face_normals, polygon_centroid, rest_on_face  # noqa: E402
from pptutor.grasping.grasp2d import grasp_on_edges  # noqa: E402
from pptutor.paths import ASSETS  # noqa: E402
from pptutor.viz.problem2d import (draw_grasp, draw_placement, draw_polygon, finish,  # noqa: E402
                                   grasp_is_antipodal, grasp_legend_handles)

#: A convex pentagon (m), counter-clockwise.
POLYGON = np.array([[0.0, 0.0], [0.08, 0.0], [0.092, 0.018], [0.06, 0.048], [0.005, 0.045]])


def _contact_pairs():
    """Contact pairs on different edges, midpoints first."""
    ts = (0.5, 0.4, 0.6, 0.3, 0.7)
    n = len(POLYGON)
    return [((e1, t1), (e2, t2)) for t1 in ts for t2 in ts for e1 in range(n) for e2 in range(e1 + 1, n)]


def main(out: Path = ASSETS / "readme.png") -> Path:
    half = REGRASP_CONE_HALF_ANGLE
    fig, axes = plt.subplots(1, 4, figsize=(13, 3.9))
    good = next(g for g in (grasp_on_edges(POLYGON, *c) for c in _contact_pairs()) if grasp_is_antipodal(g, half))
    for ax, g in zip(axes[:2], (good, grasp_on_edges(POLYGON, (0, 0.2), (2, 0.5)))):
        draw_polygon(ax, POLYGON)
        draw_grasp(ax, g, half, cone_length=0.025)
        finish(ax, POLYGON, title=("antipodal" if grasp_is_antipodal(g, half) else "not antipodal")
               + f" (cone half-angle {np.degrees(half):.0f}°)")
    fig.legend(handles=grasp_legend_handles(), loc="lower left", bbox_to_anchor=(0.03, 0.0), ncol=5, fontsize=8)
    com = polygon_centroid(POLYGON)
    normals = hull_face_normals(POLYGON)
    verdicts = [rest_on_face(POLYGON, com, n).stable for n in normals]
    draw_placement(axes[2], POLYGON, com, normals[verdicts.index(True)])
    draw_placement(axes[3], POLYGON, com, normals[verdicts.index(False)])
    fig.legend(*axes[2].get_legend_handles_labels(), loc="lower right", bbox_to_anchor=(0.99, 0.0), ncol=5,
               fontsize=8)
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    fig.savefig(out, dpi=80, metadata={"Software": None})
    plt.close(fig)
    return out


if __name__ == "__main__":
    print(main())
