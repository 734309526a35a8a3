"""The Ch. 4 scenarios on the UR5 under physics: same layout as the effect simulator, and agreement on a clear case."""
import numpy as np

from pptutor.agents.descriptor_ur5 import DescriptorPolicyOnUR5
from pptutor.envs import descriptor_actions as da
from pptutor.envs.effect_simulator import placed_pose, simulate_grasp, simulate_place
from pptutor.envs.tabletop import TabletopEnv
from pptutor.experiments.descriptor_mdp import _agreement, physics_episode
from pptutor.tasks.descriptor_pick_place import DescriptorPickPlace
from pptutor.tasks.descriptor_scenes import ground_truth_scene, settled_layout


class Oracle:
    """Chooses, from the true scene, a detected grasp and a place that the effect simulator says succeed."""

    def __init__(self, task):
        self.task, self.places, self.j = task, da.place_set(task.spec.goal), 0

    def choose(self, obs, epsilon=None):
        if obs.holding:
            return "place", self.j
        movers = [o for o in self.task.objects if o.role == "mover"]
        poses = np.array([self.task.world.object_pose(o.body) for o in movers])
        scene = ground_truth_scene(self.task.spec, 0, "test", [o.obj for o in movers], poses,
                                   np.zeros((0, 3)), np.zeros((0, 3)), np.zeros(0))
        for i, T in enumerate(obs.picks.poses):
            g = simulate_grasp(scene, T)
            if not g.success:
                continue
            for j, P in enumerate(self.places.poses):
                if self.places.orientation[j] == "side" and simulate_place(
                        movers[g.object_index].obj, placed_pose(poses[g.object_index], T, P), True).success:
                    self.j = j
                    return "pick", i
        return "pick", 0


def test_the_ur5_task_starts_from_the_simulators_layout():
    objects, poses = settled_layout("bottles-isolation", 11, "test")
    task = DescriptorPickPlace("bottles-isolation", split="test")
    task.reset(11)
    try:
        (mover,) = [o for o in task.objects if o.role == "mover"]
        assert mover.obj.name == objects[0].name
        assert np.allclose(task.world.object_pose(mover.body)[:3, 3], poses[0][:3, 3], atol=0.003)
        assert task.targets == [task.world.table_id]
    finally:
        task.close()


def test_a_pick_and_place_the_simulator_calls_good_succeeds_under_physics():
    env = TabletopEnv(DescriptorPickPlace("bottles-isolation", split="test"))
    agent = DescriptorPolicyOnUR5(env.task, Oracle(env.task), seed=0)
    agent.policy = Oracle(env.task)
    try:
        ep = physics_episode(env, agent, 900_000_002)
    finally:
        agent.close()
        env.close()
    kinds = [(e["kind"], e["success"]) for e in ep["events"]]
    assert kinds == [("grasp", True), ("place", True)], ep["events"]
    assert ep["outcome"]["task_success"]
    agree = _agreement([ep])
    assert agree["grasp"]["agree"] == 1 and agree["place"]["both"] == 1


class _ScriptedEpisode:
    """A stand-in env/agent pair that replays fixed events (t_max 2), to check how an episode ends is counted."""

    def __init__(self, events):
        from pptutor.tasks.outcome import judge_events
        self.script, self.events, self.t, self.t_max = list(events), [], 0, 2
        self.predictions = []
        self.task = self
        self._judge = judge_events

    def reset(self, seed=None):
        self.events, self.t = [], 0
        return {}, {}

    def act(self, obs):
        return None

    def step(self, action):
        ev = self.script[self.t]
        self.events.append(ev)
        self.t += 1
        return {}, ev.reward, False, self.t >= self.t_max, {"event": ev.as_dict()}

    def judge(self):
        return self._judge(self.events, 0, False, self.t_max)


def test_an_episode_that_ends_on_a_failed_place_is_not_also_counted_as_out_of_steps():
    """Def 4.2 ends an episode at a failed place; Table 4.2 then names one cause for it, not two (a
    place that fails on the last allowed step is "upside down", not "upside down" and "t > t_max")."""
    from pptutor.tasks.outcome import Event
    failed = _ScriptedEpisode([Event(0, "grasp", True, 0.0, None, 5), Event(1, "place", False, 0.0, "upside down", 5)])
    ep = physics_episode(failed, failed, 1)
    assert ep["outcome"]["failures"] == {"upside down": 1}
    idle = _ScriptedEpisode([Event(0, "grasp", True, 0.0, None, 5), Event(1, "temporary place", True, 0.0, None, 5)])
    ep = physics_episode(idle, idle, 1)
    assert ep["outcome"]["failures"] == {"t > t_max": 1}
