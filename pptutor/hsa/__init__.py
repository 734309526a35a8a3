"""pptutor.hsa: hierarchical spatial attention on tabular pegs on disks (Gualtieri 2021, Sec. 5.1-5.3.1).

Modules (chapter 03 uses all of them):

* :mod:`~pptutor.hsa.abstraction` -- the sense-move-effect observation: octants, G_p / G_d / G_e grids,
  the faulty, lookahead and deictic variants (Defs 5.2-5.4);
* :mod:`~pptutor.hsa.pegs_grid` -- the ground problem: the m^3 grid, its encoding and batched dynamics
  (Sec. 5.3.1; its gymnasium env is :mod:`pptutor.envs.pegs_tabular`, the sense-move-effect env
  :mod:`pptutor.envs.pegs_hsa`);
* :mod:`~pptutor.hsa.qstar` -- exact ground Q* by backward induction and the Q*-irrelevance check (Thm 5.2);
* :mod:`~pptutor.hsa.exact_policy` -- exact returns of observation-only policies over every initial layout;
* :mod:`~pptutor.hsa.plain_sarsa` -- Sarsa across the HSA levels, one episode at a time (the algorithm to read);
* :mod:`~pptutor.hsa.tables`, :mod:`~pptutor.hsa.tabular` -- the same learner batched over episodes (fast);
* :mod:`~pptutor.hsa.evaluation` -- learning curves over seeds and action-selection timing (Fig 5.7).

Deep HSA (Sec. 5.2.5, 5.3.2-5.3.4), for a later chapter of the course: :mod:`~pptutor.hsa.sense`,
:mod:`~pptutor.hsa.levels`, :mod:`~pptutor.hsa.parameters`, :mod:`~pptutor.hsa.qnets`,
:mod:`~pptutor.hsa.deep`, :mod:`~pptutor.hsa.deep_training`, :mod:`~pptutor.hsa.sampling`
(their own docstrings say what each holds).
"""
