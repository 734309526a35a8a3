"""pptutor.tasks: tabletop task definitions -- scene layout, reset(seed), goal test, reward and judge.

Modules (one line each; chapters that use them):

* ``base`` -- :class:`TabletopTask`: world, UR5, cameras, observation, grasp/place execution and judging (ch. 06-10);
* ``bottles_on_coasters`` -- 1-2 bottles upright onto 1-2 coasters, optional distractors (Sec. 5.3.3; ch. 06, 08, 09);
* ``pegs_on_disks`` -- 2 upright pegs onto 2 disks, Sec. 5.3.2's sizes, under physics (ch. 08);
* ``mug_upright`` -- mugs from their side or upside down to upright, optionally into a box (Sec. 5.3.4, 4.2.4; ch. 07, 08);
* ``block_on_block`` -- one block onto another (Sec. 5.3.4; ch. 08);
* ``canonical_placement`` -- any 1 of 5 objects into its canonical pose on a goal pad (Sec. 6.4.1; ch. 09, 10);
* ``bin_packing`` -- six objects into an open box, keeping the pile low (Sec. 6.4.1; ch. 09, 10);
* ``descriptor_scenes``, ``descriptor_pick_place`` -- Ch. 4's scenarios (bottles or mugs, isolation or
  clutter, mugs into a box) for the effect simulator and on the UR5 under physics (Sec. 4.2.1, 4.3; ch. 07);
* ``known_shapes`` -- the regrasp planner's percept from the true shapes (Table 6.1's GT case; ch. 09);
* ``outcome`` -- :class:`Event` per action and the judge's :class:`Outcome` (Table 4.2's rows);
* ``execution`` -- :class:`Executor`: planned arm paths played under physics, with recording;
* ``controller`` -- :class:`ArmController`: plans a move-effect action against the true scene (Def. 2.1).
"""
