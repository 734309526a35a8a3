"""pptutor.viz: the course's pictures, tables and interactive views.

Every figure is a plain function (most take a matplotlib ``ax`` first and draw into it), and every
widget only wires such functions to sliders, so tests call them without a browser.

* 2D grasps and placements: :mod:`~pptutor.viz.problem2d`, :mod:`~pptutor.viz.antipodal2d`
  (chapter 04's explorer), :mod:`~pptutor.viz.regrasp_block` (chapter 01's block in 3D);
* learning: :mod:`~pptutor.viz.rl_plots`, :mod:`~pptutor.viz.epsilon_widget`,
  :mod:`~pptutor.viz.pegs_attention`, :mod:`~pptutor.viz.hsa_images`;
* 3D scenes and the robot: :mod:`~pptutor.viz.meshcat_view`, :mod:`~pptutor.viz.ur5_plots`,
  :mod:`~pptutor.viz.ur5_replay`, :mod:`~pptutor.viz.regrasp_plots`;
* :mod:`~pptutor.viz.results_table` -- the tables that code cells print ("dissertation vs ours").
"""
