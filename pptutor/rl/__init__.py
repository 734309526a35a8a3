"""pptutor.rl: finite MDPs, exact solvers and tabular learners (Gualtieri 2021, App. A).

Modules:

* :mod:`~pptutor.rl.finite_mdp` -- the MDP as arrays, backward induction, value iteration, the
  absorbing-state (time-expanded) MDP, the Fig. A.1-shaped example (chapter 02);
* :mod:`~pptutor.rl.mdp_env` -- a FiniteMDP as a gymnasium env, exact values of any policy (chapter 02);
* :mod:`~pptutor.rl.tabular` -- Q-learning, Sarsa, Monte Carlo, n-step Sarsa, epsilon-greedy (chapters 02, 03);
* :mod:`~pptutor.rl.studies` -- runs over seeds, learning curves, the exploration study (chapter 02);
* :mod:`~pptutor.rl.history` -- POMDPs and history observations (Eq. A.9, chapter 02);
* :mod:`~pptutor.rl.dqn`, :mod:`~pptutor.rl.descriptor_qnet` -- deep Q-learning (App. A.3.2) and the
  Q-network of the descriptor-based MDP with its labelled database (Sec. 4.1.5-4.1.6, chapter 07);
  their names are exported lazily (``from pptutor.rl import train_dqn`` loads torch only then).

The public names of the tabular part are re-exported here::

    from pptutor.rl import FiniteMDP, FiniteMDPEnv, backward_induction, q_learning
"""
from pptutor.rl.finite_mdp import (FiniteMDP, backward_induction, fig_a1_mdp, random_mdp, time_expanded_mdp,
                                   value_iteration)
from pptutor.rl.history import HistoryWrapper, PartialObservation, cue_memory_env, cue_memory_pomdp
from pptutor.rl.mdp_env import FiniteMDPEnv
from pptutor.rl.tabular import (LearningResult, discrete_sizes, epsilon_greedy, epsilon_greedy_policy,
                                epsilon_greedy_probs,
                                greedy_action, greedy_policy, greedy_return, monte_carlo, n_step_sarsa,
                                q_learning, sarsa)

__all__ = [
    "FiniteMDP", "FiniteMDPEnv", "HistoryWrapper", "LearningResult", "PartialObservation",
    "backward_induction", "cue_memory_env", "fig_a1_mdp", "cue_memory_pomdp", "discrete_sizes", "epsilon_greedy",
    "epsilon_greedy_policy", "epsilon_greedy_probs", "greedy_action", "greedy_policy", "greedy_return", "monte_carlo",
    "n_step_sarsa", "q_learning", "random_mdp", "sarsa", "time_expanded_mdp", "value_iteration",
]

#: deep-learning names, imported on first use so that ``import pptutor.rl`` does not load torch
_LAZY = {name: "pptutor.rl.dqn" for name in ("ReplayMemory", "DQNResult", "dqn_targets", "linear_epsilon",
                                             "mlp_q_network", "set_deterministic", "train_dqn")}
_LAZY.update({name: "pptutor.rl.descriptor_qnet" for name in ("DescriptorQNetwork", "ExperienceDatabase",
                                                             "fit_labels", "label_database", "q_values")})
__all__ += sorted(_LAZY)


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'pptutor.rl' has no attribute {name!r}")
