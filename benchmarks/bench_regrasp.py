"""Regrasp planning time per plan on canonical scenes, per cost, graph building and search apart.

For each of ``--scenes`` canonical-placement scenes (five objects, known
shapes) the planner of Alg 6.1 runs once per cost (none, step, GQ) in one
process, then once more with two worker processes. Reported per cost: the
median wall-clock time per plan, its split into graph building (sampling
plus feasibility checks, including each object's planning world) and A*
search, the CPU time, and on every final graph the states A* expanded
against uniform-cost search (the same search with h = 0; same costs, same
graph). The machine may be shared: wall times are indicative, the
expansion ratio is not timing at all.

Run: .venv/bin/python benchmarks/bench_regrasp.py [--scenes 6] [--out assets/results]
The last line is the headline: median planning time per cost and the A* / UCS expansion ratio.
"""
from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from pptutor.agents.regrasp_agent import arrangement_goals, free_spot  # noqa: E402
from pptutor.planning.costs import make_cost  # noqa: E402
from pptutor.planning.regrasp_planner import PlannerSettings, Scene, plan_scene  # noqa: E402
from pptutor.planning.search import regrasp_search  # noqa: E402
from pptutor.tasks.canonical_placement import CanonicalPlacement  # noqa: E402
from pptutor.tasks.known_shapes import known_shape_percept  # noqa: E402

COSTS = ("none", "step", "gq")


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenes", type=int, default=6)
    ap.add_argument("--out", default=None, help="folder for regrasp_bench.json (default: print only)")
    args = ap.parse_args(argv)
    task = CanonicalPlacement()
    rows = {c: {"wall": [], "graph": [], "search": [], "cpu": [], "wall_2proc": [], "found": 0} for c in COSTS}
    a_star = ucs = 0
    for seed in range(args.scenes):
        task.reset(1000 + seed)
        per = known_shape_percept(task)
        goals = arrangement_goals(task, per)
        settings = PlannerSettings(temporary_xy=free_spot(task, per))
        scene = Scene(task.robot_base, tuple(per.obstacles))
        for c in COSTS:
            best, plans = plan_scene(per.movers, goals, make_cost(c), seed, scene, settings, processes=1)
            t = best.scene_times
            r = rows[c]
            r["wall"].append(t["wall_s"])
            r["graph"].append(t["setup_s"] + t["sample_s"] + t["graph_s"])
            r["search"].append(t["search_s"])
            r["cpu"].append(t["cpu_s"])
            r["found"] += int(best.found)
            for p in plans:                                   # same final graphs, A* against UCS
                g = p.graph
                if g is None or not g.n_grasps:
                    continue
                a = regrasp_search(g.feasible, g.kinds, g.grasp_costs, g.place_costs)
                u = regrasp_search(g.feasible, g.kinds, g.grasp_costs, g.place_costs, use_heuristic=False)
                assert a.found == u.found and (not a.found or abs(a.cost - u.cost) < 1e-9)
                a_star += a.expanded
                ucs += u.expanded
            t0 = time.perf_counter()
            plan_scene(per.movers, goals, make_cost(c), seed, scene, settings, processes=2)
            r["wall_2proc"].append(time.perf_counter() - t0)
    task.close()
    summary = {c: {k: (float(np.median(v)) if isinstance(v, list) else v) for k, v in r.items()} | {"n": args.scenes}
               for c, r in rows.items()}
    summary["a_star_expanded"], summary["ucs_expanded"] = a_star, ucs
    for c in COSTS:
        s = summary[c]
        print(f"{c:5s} median per plan: wall {s['wall']:.2f} s (graph {s['graph']:.2f} s, search {s['search']:.4f} s), "
              f"cpu {s['cpu']:.2f} s, two processes {s['wall_2proc']:.2f} s; plans found {s['found']}/{args.scenes}")
    if args.out:
        from pptutor.paths import save_results
        save_results("regrasp_bench", {"command": "python benchmarks/bench_regrasp.py --scenes "
                                       f"{args.scenes} --out assets/results", **summary}, Path(args.out))
    print("median planning s: " + ", ".join(f"{c} {summary[c]['wall']:.2f}" for c in COSTS)
          + f" | A*/UCS expansions {a_star}/{ucs} = {a_star / max(ucs, 1):.3f}")
    return summary


if __name__ == "__main__":
    main()
