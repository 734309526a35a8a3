"""pptutor.envs: every task as a gymnasium environment, registered as ``pptutor/NAME-v0`` on import.

Modules (one line each; chapters that use them):

* ``tabletop`` -- :class:`TabletopEnv`: any tabletop task (UR5, physics, two depth
  cameras) with the move-effect action of Def. 2.1 (ch. 06 onward);
* ``registry`` -- the constructors behind the registered ids and their list (:data:`ENVIRONMENTS`);
* ``pegs_tabular`` -- tabular pegs on disks, the ground MDP of Sec. 5.3.1 (ch. 03);
* ``gridworld`` -- text-drawn gridworlds as finite MDPs (ch. 02).

Usage::

    import gymnasium, pptutor.envs
    env = gymnasium.make("pptutor/BottlesOnCoasters-v0", bottles=2, coasters=2, start="mixed")
"""
from pptutor.envs.registry import ENVIRONMENTS, register_all

register_all()

__all__ = ["ENVIRONMENTS", "register_all"]
