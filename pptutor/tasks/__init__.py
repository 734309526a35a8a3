"""pptutor.tasks: tabletop task definitions -- scene layout, reset(seed), goal test, reward and judge.

Modules (one line each; chapters that use them):

* ``base`` -- :class:`TabletopTask`: world, UR5, cameras, observation, grasp/place execution and judging (ch. 06-10);
* ``bottles_on_coasters`` -- 1-2 bottles upright onto 1-2 coasters, optional distractors (Sec. 5.3.3; ch. 06, 08, 09);
* ``outcome`` -- :class:`Event` per action and the judge's :class:`Outcome` (Table 4.2's rows);
* ``execution`` -- :class:`Executor`: planned arm paths played under physics, with recording;
* ``controller`` -- :class:`ArmController`: plans a move-effect action against the true scene (Def. 2.1).
"""
