"""pptutor.agents: methods that act on the task environments through one protocol, ``reset()`` and ``act(obs)``.

Modules (one line each; chapters that use them):

* ``base`` -- the :class:`Agent` protocol, :class:`RandomAgent` (the random baseline) and :func:`run_episode` (ch. 06-10);
* ``pipeline`` -- chapter 06's modular pick-and-place as seven stages (sense ... judge) and
  :func:`run_bottle_to_coaster`, their composition (ch. 06);
* ``primitive_grasps`` -- grasp candidates on fitted cylinders and boxes, their filters and ranking,
  and the place poses a grasp implies (ch. 06, 07);
* ``scripted`` -- :class:`ScriptedPipeline`: those stages as an agent on every tabletop env (ch. 06-09);
* ``regrasp_agent`` -- :class:`RegraspAgent`: perceive, arrange, plan regrasps (Alg. 6.1), act (ch. 09, 10).
"""
