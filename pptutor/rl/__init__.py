"""pptutor.rl: finite MDPs, exact solvers and tabular learners (Gualtieri 2021, App. A).

The public names are re-exported here::

    from pptutor.rl import FiniteMDP, FiniteMDPEnv, backward_induction, q_learning
"""
from pptutor.rl.finite_mdp import FiniteMDP, backward_induction, fig_a1_mdp, random_mdp, value_iteration
from pptutor.rl.history import HistoryWrapper, PartialObservation, cue_memory_env, cue_memory_pomdp
from pptutor.rl.mdp_env import FiniteMDPEnv
from pptutor.rl.tabular import (LearningResult, discrete_sizes, epsilon_greedy, epsilon_greedy_probs,
                                greedy_action, greedy_policy, greedy_return, monte_carlo, n_step_sarsa,
                                q_learning, sarsa)

__all__ = [
    "FiniteMDP", "FiniteMDPEnv", "HistoryWrapper", "LearningResult", "PartialObservation",
    "backward_induction", "cue_memory_env", "fig_a1_mdp", "cue_memory_pomdp", "discrete_sizes", "epsilon_greedy",
    "epsilon_greedy_probs", "greedy_action", "greedy_policy", "greedy_return", "monte_carlo",
    "n_step_sarsa", "q_learning", "random_mdp", "sarsa", "value_iteration",
]
