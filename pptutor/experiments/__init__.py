"""pptutor.experiments: the scripts whose stored results the chapters show.

Each module has ``run(quick=False, out=RESULTS, ...) -> dict`` and a ``main(argv)`` command line
(``python -m pptutor.experiments.NAME --help``); its results file in ``assets/results/`` records the
settings, seeds, library version, wall time and the command that made it. A chapter names the command
beside every stored number, and a test runs every script in its quick setting.

* :mod:`~pptutor.experiments.grasp2d_agreement` -- 2D geometry against pymunk physics (chapter 04);
* :mod:`~pptutor.experiments.pegs_tabular` -- tabular HSA on pegs on disks (chapter 03, Fig 5.7);
* :mod:`~pptutor.experiments.train_grasp_classifier` -- the grasp classifier of chapter 05 (Alg 4.1);
* :mod:`~pptutor.experiments.bottle_to_coaster` -- the chapter-06 UR5 pipeline's success rates;
* :mod:`~pptutor.experiments.descriptor_mdp` -- learning over detected grasps (Ch. 4, Tables 4.1-4.2);
* :mod:`~pptutor.experiments.deep_hsa` -- deep HSA (Sec. 5.3.2-5.3.4);
* :mod:`~pptutor.experiments.regrasp` -- regrasp planning on known shapes (Table 6.2);
* :mod:`~pptutor.experiments.uncertain_data`, :mod:`~pptutor.experiments.uncertain_training`,
  :mod:`~pptutor.experiments.uncertain_demo`, :mod:`~pptutor.experiments.uncertain_regrasp` --
  perception under uncertainty and the planner that uses it (Sec. 6.2-6.4, App. C).
"""
