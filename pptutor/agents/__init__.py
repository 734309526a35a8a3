"""pptutor.agents: methods that act on the task environments through one protocol, ``reset()`` and ``act(obs)``.

Modules (one line each; chapters that use them):

* ``base`` -- the :class:`Agent` protocol, :class:`RandomAgent` (the random baseline) and :func:`run_episode` (ch. 06-10);
* ``pipeline`` -- chapter 06's modular pick-and-place as seven stages (sense ... judge) and
  :func:`run_bottle_to_coaster`, their composition (ch. 06);
* ``primitive_grasps`` -- grasp candidates on fitted cylinders and boxes, their filters and ranking,
  and the place poses a grasp implies (ch. 06, 07);
* ``scripted`` -- :class:`ScriptedPipeline`: those stages as an agent on every tabletop env (ch. 06-09);
* ``descriptor_sarsa``, ``descriptor_baselines``, ``descriptor_ur5`` -- Alg. 4.2's Sarsa on the
  descriptor-based MDP, Table 4.1's baselines, and the learned policy on the UR5 (ch. 07);
* ``deep_hsa`` -- a trained deep HSA policy driving the UR5 task environments (ch. 08);
* ``regrasp_agent`` -- perceive, arrange, plan a regrasp and act, as one agent (Fig. 6.1; ch. 09, 10).
"""
