"""pptutor.agents: methods that act on the task environments through one protocol, ``reset()`` and ``act(obs)``.

Modules (one line each; chapters that use them):

* ``base`` -- the :class:`Agent` protocol, :class:`RandomAgent` (the random baseline) and :func:`run_episode` (ch. 06 onward).
"""
