"""pptutor.planning: arm motions, regrasp plans and arrangements.

Modules (one line each; chapters that use them):

* ``motion`` -- RRT-Connect, shortcutting, time scaling (ch. 06);
* ``arm_planner`` -- :class:`PlanningWorld`: the UR5 and obstacles in a private pybullet client (ch. 06-10);
* ``pick_place`` -- the arm motions of one pick and one place (ch. 06-10);
* ``regrasp_example`` -- the block of Fig. 2.2 as a toy regrasp problem (ch. 01, 09);
* ``object_cloud`` -- :class:`ObjectCloud`: a completed cloud, the regrasp planner's input (ch. 09, 10);
* ``regrasp_samplers`` -- antipodal grasp and stable temporary-place samples (Alg. 6.1 lines 3-4; ch. 09);
* ``reachability`` -- UR5 IK plus collision checks of hand poses, the graph's feasibility test (ch. 09);
* ``regrasp_graph`` -- the grasps x places matrix of Fig. 6.3, grown incrementally (ch. 09);
* ``search`` -- A* with a consistent heuristic over the regrasp graph (Sec. 6.3.1; ch. 09);
* ``costs`` -- Eq. 6.3 with none / step / GQ costs, pluggable for uncertainty-aware ones (ch. 09, 10);
* ``regrasp_planner`` -- Alg. 6.1's loop and one planner per object in a process pool (ch. 09, 10);
* ``arrangement`` -- goals: canonical oracle, bottles on coasters, height-map bin packing (Sec. 6.2.2; ch. 09, 10).
"""
