"""pptutor.envs: every task as a gymnasium environment, registered as ``pptutor/NAME-v0`` on import.

Modules (one line each; chapters that use them):

* ``tabletop`` -- :class:`TabletopEnv`: any tabletop task (UR5, physics, two depth
  cameras) with the move-effect action of Def. 2.1 (ch. 06-10);
* ``registry`` -- the constructors behind the registered ids and their list (:data:`ENVIRONMENTS`);
* ``gridworld`` -- text-drawn gridworlds as finite MDPs (ch. 02);
* ``pegs_tabular`` -- tabular pegs on disks, the ground MDP of Sec. 5.3.1 (ch. 03);
* ``pegs_hsa`` -- the same task seen through HSA's sense-move-effect observations (Defs 5.2-5.4, ch. 03);
* ``descriptor_actions``, ``descriptor_mdp``, ``effect_simulator`` -- the descriptor-based MDP of
  Def. 4.2 over simulated pick and place effects (ch. 07);
* ``sme_domain``, ``sme_pegs``, ``sme_bottles``, ``sme_blocks`` -- fast move-effect domains for
  training deep HSA (ch. 08); ``hsa_tasks`` -- the UR5 task variants its policies are tested on.

Every id of :data:`ENVIRONMENTS` passes ``gymnasium.utils.env_checker.check_env``
(``tests/test_task_envs.py``).

Usage::

    import gymnasium, pptutor.envs
    env = gymnasium.make("pptutor/BottlesOnCoasters-v0", bottles=2, coasters=2, start="mixed")
"""
from pptutor.envs.registry import ENVIRONMENTS, register_all

register_all()

__all__ = ["ENVIRONMENTS", "register_all"]
