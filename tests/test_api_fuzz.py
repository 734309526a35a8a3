"""Bad input, proved (issue 17): every public callable rejects a bad argument by name.

A property-based fuzz (Hypothesis) of the whole public API: the callables are
enumerated from the packages themselves (``tests/fuzz_engine.py``), so a new
function is covered without being listed; each gets one valid call from the
strategies and declared examples of ``tests/fuzz_examples.py``, then one
argument at a time is replaced by a bad value (NaN, inf, empty, wrong shape,
non-unit normal, reflection, string, None, bool for a number, float for an
int, negative, zero, huge, unknown option, non-power of two), each call in a
forked child with a time limit. A call passes only when it raises a
``ValueError``/``TypeError`` from pptutor that names the argument (or, for an
empty batch, returns an empty result). What a function accepts on purpose is
declared next to it with :func:`pptutor.checks.accepts`.

``make test`` runs a seeded sample (``SAMPLE_CALLABLES`` callables per package
outside the ``SLOW`` list of ``fuzz_examples``, ``SAMPLE_MUTATIONS`` mutations
each); ``make test-fuzz`` runs every mutation
(``PPTUTOR_FUZZ=full``), writes ``build/fuzz/*.json`` and prints the outcome
table. ``PPTUTOR_FUZZ_SEED`` changes the sample.

:data:`KNOWN_FAILURES` lists the callables that still fail, with the reason;
the list may only shrink: in the full run a listed callable that passes fails
the test until it is removed.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import fuzz_engine as fe  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
MODE = os.environ.get("PPTUTOR_FUZZ", "sample")
SEED = int(os.environ.get("PPTUTOR_FUZZ_SEED", "0"))
OUT = ROOT / "build" / "fuzz"
WORKER_TIMEOUT = {"sample": 900, "full": 3600}

#: callable -> why it still fails (bad input not yet rejected by name); emptied as modules are fixed
KNOWN_FAILURES: dict[str, str] = {
    "pptutor.agents.deep_hsa.evaluate_on_task": "10 bad values (ignored, nonfinite, unnamed) of cfg, seeds, test_clutter",
    "pptutor.agents.deep_hsa.reachable": "8 bad values (other, silent, unnamed) of poses, base_pose, hand",
    "pptutor.agents.deep_hsa.scene_points": "3 bad values (unnamed) of obs",
    "pptutor.agents.descriptor_baselines.ShapePrimitivesAgent": "4 bad values (silent) of places, k (module of the ch07 chapter work, left to its owner)",
    "pptutor.agents.descriptor_baselines.UniformAgent": "1 bad values (silent) of n_places (module of the ch07 chapter work, left to its owner)",
    "pptutor.agents.descriptor_baselines.primitive_grasp": "22 bad values (ignored, other, silent, unnamed) of poses, cyl, up, ... (module of the ch07 chapter work, left to its owner)",
    "pptutor.agents.descriptor_baselines.primitive_place": "26 bad values (ignored, other, silent, unnamed) of places, grasp_pose, cyl, ... (module of the ch07 chapter work, left to its owner)",
    "pptutor.agents.descriptor_sarsa.DescriptorSarsaAgent": "3 bad values (silent) of net (module of the ch07 chapter work, left to its owner)",
    "pptutor.agents.descriptor_sarsa.RoundRecord": "74 bad values (ignored, silent) of round, epsilon, episodes, ... (module of the ch07 chapter work, left to its owner)",
    "pptutor.agents.descriptor_sarsa.SarsaSettings": "19 bad values (nonfinite, silent) of rounds, episodes_per_round, episodes_per_scene, ... (module of the ch07 chapter work, left to its owner)",
    "pptutor.agents.descriptor_sarsa.epsilon_schedule": "1 bad values (silent) of n_rounds (module of the ch07 chapter work, left to its owner)",
    "pptutor.agents.descriptor_sarsa.load_agent": "2 bad values (unnamed) of path (module of the ch07 chapter work, left to its owner)",
    "pptutor.agents.descriptor_sarsa.save_agent": "8 bad values (ignored, other, unnamed) of path, net, meta (module of the ch07 chapter work, left to its owner)",
    "pptutor.agents.descriptor_ur5.DescriptorPolicyOnUR5": "11 bad values (nonfinite, silent, unnamed) of policy, volume, n_samples, ... (module of the ch07 chapter work, left to its owner)",
    "pptutor.agents.pipeline.Candidates": "1 bad values (silent) of poses",
    "pptutor.agents.pipeline.EpisodeResult": "3 bad values (ignored, silent) of sim_time, tilt_deg, centre_offset",
    "pptutor.agents.pipeline.Estimates": "3 bad values (silent) of mover, target, mover_segment",
    "pptutor.agents.pipeline.estimate": "9 bad values (other, unnamed) of segments, mover, target",
    "pptutor.agents.pipeline.execute": "7 bad values (other, unnamed) of task, the_plan, body",
    "pptutor.agents.pipeline.grasp_candidates": "4 bad values (ignored, other) of est, rng",
    "pptutor.agents.pipeline.judge": "3 bad values (other) of task",
    "pptutor.agents.pipeline.plan": "9 bad values (other) of task, est, cands",
    "pptutor.agents.pipeline.planning_world": "6 bad values (other) of task, est",
    "pptutor.agents.pipeline.segment": "3 bad values (other) of task",
    "pptutor.agents.pipeline.sense": "3 bad values (other) of task",
    "pptutor.agents.pipeline.timed": "6 bad values (ignored, other) of timings, stage",
    "pptutor.agents.primitive_grasps.box_grasps": "4 bad values (other) of est, hand",
    "pptutor.agents.primitive_grasps.geometric_grasps": "5 bad values (other, silent) of est, hand, min_height",
    "pptutor.agents.primitive_grasps.place_poses": "1 bad values (silent) of clearance",
    "pptutor.agents.primitive_grasps.task_filter": "1 bad values (ignored) of min_height",
    "pptutor.agents.scripted.Recipe": "1 bad values (silent) of clearance",
    "pptutor.envs.descriptor_actions.PickActions": "19 bad values (nonfinite, silent) of poses, scores, descriptors (module of the ch07 chapter work, left to its owner)",
    "pptutor.envs.descriptor_actions.PlaceSet": "25 bad values (nonfinite, silent) of poses, orientation, height, ... (module of the ch07 chapter work, left to its owner)",
    "pptutor.envs.descriptor_actions.QInput": "25 bad values (nonfinite, silent) of state_image, state_place, action_image, ... (module of the ch07 chapter work, left to its owner)",
    "pptutor.envs.descriptor_actions.descriptor_stack": "8 bad values (ignored, unnamed) of points, normals, poses, ... (module of the ch07 chapter work, left to its owner)",
    "pptutor.envs.descriptor_actions.detect_picks": "16 bad values (other, silent, unnamed) of points, model, threshold, ... (module of the ch07 chapter work, left to its owner)",
    "pptutor.envs.descriptor_actions.initial_state": "7 bad values (other, silent, unnamed) of n_places, shape (module of the ch07 chapter work, left to its owner)",
    "pptutor.envs.descriptor_actions.pick_action": "7 bad values (nonfinite, other, silent, unnamed) of descriptor, n_places (module of the ch07 chapter work, left to its owner)",
    "pptutor.envs.descriptor_actions.place_action": "7 bad values (other, silent, unnamed) of n_places, shape (module of the ch07 chapter work, left to its owner)",
    "pptutor.envs.descriptor_actions.state_after_pick": "7 bad values (nonfinite, other, silent, unnamed) of descriptor, n_places (module of the ch07 chapter work, left to its owner)",
    "pptutor.envs.descriptor_actions.state_after_place": "7 bad values (nonfinite, other, silent, unnamed) of state_image, n_places (module of the ch07 chapter work, left to its owner)",
    "pptutor.envs.descriptor_mdp.DescriptorMDP": "13 bad values (nonfinite, silent, unnamed) of volume, shape, detector (module of the ch07 chapter work, left to its owner)",
    "pptutor.envs.descriptor_mdp.DescriptorMDPEnv": "10 bad values (nonfinite, silent, unnamed) of scenario, volume, detector (module of the ch07 chapter work, left to its owner)",
    "pptutor.envs.descriptor_mdp.Observation": "26 bad values (nonfinite, silent) of state_image, state_place, picks, ... (module of the ch07 chapter work, left to its owner)",
    "pptutor.envs.descriptor_mdp.StepInfo": "23 bad values (ignored, silent) of kind, grasp_success, place_success, ... (module of the ch07 chapter work, left to its owner)",
    "pptutor.envs.effect_simulator.GraspEffect": "9 bad values (silent) of success, object_index (module of the ch07 chapter work, left to its owner)",
    "pptutor.envs.effect_simulator.PlaceEffect": "30 bad values (nonfinite, silent) of success, reward, temporary_ok, ... (module of the ch07 chapter work, left to its owner)",
    "pptutor.envs.effect_simulator.placed_pose": "7 bad values (unnamed) of T_grasp (module of the ch07 chapter work, left to its owner)",
    "pptutor.envs.effect_simulator.rest_on_floor": "8 bad values (nonfinite, other, silent, unnamed) of obj, floor (module of the ch07 chapter work, left to its owner)",
    "pptutor.envs.effect_simulator.simulate_grasp": "11 bad values (ignored, other) of scene, hand, half_angle (module of the ch07 chapter work, left to its owner)",
    "pptutor.envs.effect_simulator.simulate_place": "4 bad values (ignored, silent) of goal, box_xy (module of the ch07 chapter work, left to its owner)",
    "pptutor.envs.hsa_tasks.SquareBlockOnBlock": "7 bad values (ignored, silent, unnamed) of pool (module of the ch08 chapter work, left to its owner)",
    "pptutor.envs.hsa_tasks.SquareBottlesOnCoasters": "7 bad values (ignored, silent, unnamed) of pool (module of the ch08 chapter work, left to its owner)",
    "pptutor.envs.hsa_tasks.physics_env": "4 bad values (ignored, unnamed) of cfg, test_clutter (module of the ch08 chapter work, left to its owner)",
    "pptutor.envs.sme_blocks.BlocksDomain": "1 bad values (other) of hand (module of the ch08 chapter work, left to its owner)",
    "pptutor.envs.sme_blocks.blocks_hierarchy": "7 bad values (unnamed) of n_angles (module of the ch08 chapter work, left to its owner)",
    "pptutor.envs.sme_bottles.BottlesDomain": "1 bad values (other) of hand (module of the ch08 chapter work, left to its owner)",
    "pptutor.envs.sme_bottles.bottles_hierarchy": "7 bad values (unnamed) of n_orient (module of the ch08 chapter work, left to its owner)",
    "pptutor.envs.sme_pegs.pegs_hierarchy": "7 bad values (unnamed) of samples (module of the ch08 chapter work, left to its owner)",
    "pptutor.geometry.transforms.check_poses": "7 bad values (unnamed) of T",
    "pptutor.grasping.classifier.GraspCNN": "12 bad values (other, silent, unnamed) of shape, channels",
    "pptutor.grasping.classifier.predict_proba": "5 bad values (ignored, other, unnamed) of model, batch_size, n_threads",
    "pptutor.grasping.classifier.save_checkpoint": "8 bad values (ignored, other, unnamed) of path, model, meta",
    "pptutor.grasping.classifier.train_classifier": "1 bad values (unnamed) of descriptors",
    "pptutor.grasping.dataset.scene_examples": "8 bad values (silent, unnamed) of objects, shape, half_angle",
    "pptutor.grasping.dataset.sense_scene": "10 bad values (unnamed) of objects, clutter_region, surface_points_per_object, ...",
    "pptutor.grasping.detector.describe_candidates": "16 bad values (other, silent, unnamed) of points, normals, candidates, ...",
    "pptutor.grasping.grasp2d.grasp_on_edges": "12 bad values (unnamed) of contact1, contact2",
    "pptutor.grasping.hand.hand_collides": "9 bad values (ignored, other, silent, unnamed) of local_points, hand",
    "pptutor.grasping.hand.in_box": "17 bad values (ignored, silent, unnamed) of local_points, lower, upper",
    "pptutor.grasping.sampler.back_off": "16 bad values (ignored, other, silent, unnamed) of local, hand, step",
    "pptutor.hsa.abstraction.GridContents": "47 bad values (silent) of xyz, on_grid, shows_p, ...",
    "pptutor.hsa.abstraction.cell_codes": "3 bad values (other) of scene",
    "pptutor.hsa.abstraction.cell_of_actions": "4 bad values (ignored, unnamed) of actions",
    "pptutor.hsa.abstraction.grid_contents": "23 bad values (ignored, other, silent, unnamed) of pegs, disks, m, ...",
    "pptutor.hsa.abstraction.morton_code": "14 bad values (ignored, other, silent, unnamed) of xyz, m",
    "pptutor.hsa.abstraction.observation_codes": "13 bad values (other, silent, unnamed) of scene, prefix, level",
    "pptutor.hsa.abstraction.observe": "1 bad values (unnamed) of pegs",
    "pptutor.hsa.abstraction.octant_codes": "3 bad values (ignored, unnamed) of summaries",
    "pptutor.hsa.abstraction.octant_side": "14 bad values (ignored, silent, unnamed) of m, level",
    "pptutor.hsa.abstraction.octant_summaries": "14 bad values (ignored, other, silent, unnamed) of scene, focus, level",
    "pptutor.hsa.abstraction.pack_grids": "3 bad values (unnamed) of summaries",
    "pptutor.hsa.abstraction.refine_focus": "23 bad values (ignored, silent, unnamed) of focus, level, action, ...",
    "pptutor.hsa.abstraction.unpack_grids": "6 bad values (ignored, silent, unnamed) of code",
    "pptutor.hsa.deep.Decision": "20 bad values (nonfinite, silent) of T_e, inputs, actions, ... (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.deep.DeepHSA": "19 bad values (ignored, nonfinite, other, silent, unnamed) of include_time, t_max, weight_decay, ... (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.deep.ReplayMemory": "7 bad values (other, silent, unnamed) of capacity, shape (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.deep.monte_carlo_targets": "6 bad values (nonfinite, silent, unnamed) of rewards (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.deep_training.TrainSettings": "8 bad values of episodes, explore, greedy, batch, steps, train_every not rejected by name (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.deep_training.Trainer": "9 bad values of agent, domain, settings not rejected by name (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.deep_training.TrainingLog": "12 bad values of returns, epsilons, losses, wall not rejected by name (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.deep_training.choose": "19 bad values of agent, points, holding, hand_image, t not rejected by name (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.deep_training.evaluate_policy": "12 bad values of agent, domain, seeds not rejected by name (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.deep_training.play_episode": "16 bad values of agent, domain, learn, gamma not rejected by name (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.deep_training.train": "22 bad values of agent, domain, settings, save_every, show_progress, desc, on_episode not rejected by name (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.evaluation.Curves": "10 bad values of n_episodes, segment, segments, edges, log_bins, n_values not rejected by name",
    "pptutor.hsa.evaluation.action_selection_seconds": "5 bad values of seed not rejected by name",
    "pptutor.hsa.evaluation.bin_means": "11 bad values of returns, edges not rejected by name",
    "pptutor.hsa.evaluation.log_bin_edges": "2 bad values of n_episodes, n_bins not rejected by name",
    "pptutor.hsa.evaluation.variant_curves": "3 bad values of seeds, n_episodes, n_bins not rejected by name",
    "pptutor.hsa.exact_policy.PolicyReturn": "3 bad values (silent) of n_layouts, mean_return, n_below_optimum",
    "pptutor.hsa.exact_policy.exact_policy_return": "4 bad values (ignored, unnamed) of policy, chunk",
    "pptutor.hsa.exact_policy.first_octant": "6 bad values (ignored, other, silent, unnamed) of preferences",
    "pptutor.hsa.exact_policy.octant_flags": "5 bad values (ignored, silent, unnamed) of codes",
    "pptutor.hsa.exact_policy.policy_returns": "15 bad values (ignored, silent, unnamed) of policy, pegs, disks",
    "pptutor.hsa.exact_policy.sampled_policy_return": "4 bad values (other, unnamed) of policy, n_layouts",
    "pptutor.hsa.exact_policy.two_peg_policy": "24 bad values (ignored, silent, unnamed) of codes, level, t, ...",
    "pptutor.hsa.levels.Hierarchy": "12 bad values (nonfinite, silent, unnamed) of grasp, place, directions, ... (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.levels.Level": "28 bad values (nonfinite, silent) of kind, z, d, ... (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.levels.cell_centres": "8 bad values (nonfinite, other, silent, unnamed) of length, n (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.levels.choice_level": "3 bad values (silent, unnamed) of z, rotations (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.levels.position_level": "6 bad values (unnamed) of z, d, samples (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.levels.rotation_level": "2 bad values (unnamed) of z (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.parameters.HSAParameters": "25 bad values (nonfinite, silent) of L, z, d, ... (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.parameters.flat_samples": "2 bad values (unnamed) of workspace (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.parameters.hierarchical_samples": "2 bad values (unnamed) of workspace (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.parameters.hsa_parameters": "2 bad values (unnamed) of workspace (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.parameters.volume_samples": "1 bad values (silent) of alpha (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.pegs_grid.as_action": "7 bad values (ignored, unnamed) of n_actions",
    "pptutor.hsa.pegs_grid.cell_coords": "14 bad values (ignored, other, silent, unnamed) of index, m",
    "pptutor.hsa.pegs_grid.cell_index": "14 bad values (ignored, other, silent, unnamed) of xyz, m",
    "pptutor.hsa.pegs_grid.placed_mask": "10 bad values (other, silent) of pegs, disks",
    "pptutor.hsa.pegs_grid.sample_initial_states": "2 bad values (other, silent) of batch",
    "pptutor.hsa.pegs_grid.step_batch": "25 bad values (ignored, other, silent, unnamed) of pegs, disks, cells, ...",
    "pptutor.hsa.pegs_grid.validate_layout": "2 bad values (unnamed) of pegs, n",
    "pptutor.hsa.plain_sarsa.PlainSarsaResult": "1 bad values (silent) of returns",
    "pptutor.hsa.qnets.LookaheadQNetwork": "8 bad values (other, unnamed) of in_channels, n_px, widths (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.qnets.OrientationQNetwork": "9 bad values (other, unnamed) of in_channels, n_px, n_outputs, ... (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.qnets.PositionQNetwork": "10 bad values (other, unnamed) of in_channels, n_px, output_shape, ... (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.qnets.level_network": "14 bad values (ignored, other, unnamed) of level, in_channels, n_px, ... (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.qnets.n_parameters": "3 bad values (other) of net (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.qstar.IrrelevanceReport": "5 bad values (silent, unnamed) of n_disk_layouts, n_states, n_observations",
    "pptutor.hsa.qstar.check_q_irrelevance": "8 bad values (ignored, silent, unnamed) of reachable_only, seed",
    "pptutor.hsa.qstar.decode_key": "21 bad values (ignored, other, silent, unnamed) of key, m, n",
    "pptutor.hsa.qstar.peg_layouts": "15 bad values (other, silent, unnamed) of m, n",
    "pptutor.hsa.sampling.Candidate": "30 bad values of T_e, p, actions, inputs, values not rejected by name (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.sampling.eq53_factor": "7 bad values of q, q_min, q_max not rejected by name (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.sampling.n_trial": "19 bad values of agent, points, holding, hand_image, t not rejected by name (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.sampling.shifted_level": "3 bad values of level not rejected by name (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.sampling.top_n": "21 bad values of agent, points, holding, hand_image, t, q_min, q_max not rejected by name (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.sense.crop_mask": "11 bad values (ignored, other, silent, unnamed) of local, z (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.sense.pixel_of": "3 bad values (silent, unnamed) of z, n (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.sense.project": "22 bad values (ignored, other, silent, unnamed) of local, z, n, ... (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.sense.sense": "4 bad values (silent, unnamed) of points, z, directions (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.sense.sense_fast": "30 bad values (ignored, other, silent, unnamed) of points, T_s, z, ... (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.sense.to_sensor_frame": "12 bad values (ignored, nonfinite, silent, unnamed) of points, T_s (module of the ch08 chapter work, left to its owner)",
    "pptutor.hsa.tables.optimistic_values": "7 bad values (other, silent, unnamed) of t_max",
    "pptutor.hsa.tabular.PegsTrainResult": "2 bad values (silent) of returns, seconds",
    "pptutor.hsa.tabular.run_episodes": "21 bad values (ignored, other, silent, unnamed) of table, batch, epsilon, ...",
    "pptutor.hsa.tabular.train_pegs_on_disks": "3 bad values (other, silent) of n_episodes, batch, window",
    "pptutor.perception.completion.complete": "8 bad values (silent, unnamed) of model, segments (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.completion.frame_offset": "6 bad values (ignored, nonfinite, unnamed) of partial (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.completion.from_network": "11 bad values (nonfinite, unnamed) of points, offset (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.completion.outward_normals": "4 bad values (ignored, silent, unnamed) of k (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.completion.reliability": "10 bad values (nonfinite, silent, unnamed) of predicted, observed (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.completion.to_network": "11 bad values (nonfinite, unnamed) of points, offset (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.completion.within_beta": "11 bad values (other, silent, unnamed) of points, surface (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.cylinder_fit.Cylinder": "31 bad values of centre, axis, radius, height, inliers not rejected by name (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.cylinder_fit.cylinder_residuals": "20 bad values of centre, axis, radius not rejected by name (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.cylinder_fit.fit_cylinder": "7 bad values of normals, max_angle_deg not rejected by name (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.cylinder_fit.kmeans": "1 bad values of n_iter not rejected by name (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.cylinder_fit.up_axis": "11 bad values of cyl, points, margin not rejected by name (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.instance_segmentation.SegmentationResult": "42 bad values (nonfinite, silent) of points, pmask, scores, ... (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.instance_segmentation.instance_boxes": "19 bad values (nonfinite, other, silent, unnamed) of points_n, labels, n_objects (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.instance_segmentation.knn": "13 bad values (ignored, other, silent, unnamed) of x, k (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.instance_segmentation.match_slots": "18 bad values (ignored, other, unnamed) of pmask, boxes, labels, ... (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.instance_segmentation.normalise": "5 bad values (nonfinite, unnamed) of points (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.instance_segmentation.segment_cloud": "11 bad values (ignored, other, unnamed) of model, min_points, n_points (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.instance_segmentation.segmentation_accuracy": "11 bad values (nonfinite, other, silent, unnamed) of pred, truth (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.instance_segmentation.segmentation_loss": "16 bad values (other, silent, unnamed) of out, labels_batch, points_batch (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.pointnet.SharedMLP": "5 bad values (ignored, silent, unnamed) of sizes, last_relu (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.pointnet.chamfer": "6 bad values (other) of a, b (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.pointnet.chamfer_np": "12 bad values (nonfinite, other, unnamed) of a, b (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.pointnet.deterministic": "6 bad values (ignored, unnamed) of seed, n_threads (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.pointnet.load_checkpoint": "5 bad values (unnamed) of path, build (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.pointnet.max_pool": "3 bad values (other) of x (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.pointnet.nearest_distances": "6 bad values (other) of a, b (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.pointnet.save_checkpoint": "9 bad values (other, unnamed) of model, path, settings, ... (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.primitives.BottleEstimate": "29 bad values (nonfinite, silent) of pose, length, slab_s, ... (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.primitives.BoxEstimate": "13 bad values (nonfinite, silent) of pose, extents (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.primitives.CoasterEstimate": "13 bad values (nonfinite, silent) of centre, radius (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.primitives.concentric_circle_fit": "3 bad values (ignored, unnamed) of labels (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.primitives.estimate_lying_bottle": "7 bad values (silent, unnamed) of slab (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.primitives.estimate_upright_bottle": "7 bad values (silent, unnamed) of slab (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.scene_perception.PerceivedObject": "43 bad values (nonfinite, silent) of segment, points, normals, ... (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.scene_perception.ScenePerception": "28 bad values (nonfinite, silent) of points, labels, objects, ... (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.scene_perception.perceive_scene": "15 bad values (silent, unnamed) of seg_model, comp_model, min_points, ... (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.segmentation.Segment": "21 bad values (nonfinite, silent) of object_id, category, points, ... (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.segmentation.ground_truth_segments": "3 bad values (other) of categories (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.segmentation.segments_from_observation": "7 bad values (other, silent, unnamed) of obs, categories (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.sensing.cameras_from_observation": "3 bad values (unnamed) of obs (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.sensing.cloud_from_observation": "6 bad values (ignored, silent, unnamed) of obs, keep_robot (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.success_prediction.grasp_descriptors": "9 bad values (other, silent, unnamed) of poses, hand, n_points (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.success_prediction.place_descriptors": "2 bad values (other, silent) of transforms, n_points (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.success_prediction.predict": "15 bad values (ignored, nonfinite, other, silent, unnamed) of model, descriptors, batch (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.success_prediction.predict_grasps": "5 bad values (other, silent, unnamed) of model, poses, hand (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.success_prediction.predict_places": "4 bad values (silent, unnamed) of model, transforms (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.training.train_completion": "25 bad values of examples, n_uncertainty_steps, n_surface, beta, seed, save_every not rejected by name (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.training.train_segmentation": "10 bad values of scenes, seed, save_every not rejected by name (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.training.train_success": "18 bad values of descriptors, labels, seed, save_every not rejected by name (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.uncertainty.completion_sigma": "1 bad values (silent) of u_bar (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.uncertainty.random_directions": "2 bad values (other, silent) of n (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.uncertainty.sample_labels": "8 bad values (ignored, silent, unnamed) of distribution, labels (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.uncertainty.sample_shapes": "18 bad values (ignored, silent, unnamed) of model, distribution, labels, ... (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.uncertainty.within_probability": "2 bad values (silent) of sigma (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.workspace.crop_to_workspace": "2 bad values (ignored, unnamed) of fixtures, margin (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.workspace.resample": "2 bad values (other, silent) of n_have, n_want (module of the ch10 chapter work, left to its owner)",
    "pptutor.perception.workspace.workspace_mask": "2 bad values (ignored, unnamed) of fixtures, margin (module of the ch10 chapter work, left to its owner)",
    "pptutor.planning.arm_planner.PlanningWorld": "2 bad values (silent, unnamed) of table_half_extents, margin (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.arrangement.HeightMapPacker": "28 bad values (nonfinite, silent, unnamed) of box_pose, n_goals, wall_gap, ... (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.arrangement.bottle_goals": "16 bad values (other, silent, unnamed) of bottle, index, clearance (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.arrangement.canonical_goals": "2 bad values (silent, unnamed) of start_poses, clearance (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.costs.GraspQualityCost": "1 bad values (silent) of half_angle (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.motion.BoxWorld": "2 bad values of lower, upper not rejected by name (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.motion.interpolate": "2 bad values of q0, q1 not rejected by name (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.motion.path_is_free": "5 bad values of is_free, path not rejected by name (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.motion.path_length": "2 bad values of path not rejected by name (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.motion.plan": "9 bad values of q_start, q_goal, is_free, lower, upper, max_iters, shortcut_iters not rejected by name (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.motion.rrt_connect": "8 bad values of q_start, q_goal, is_free, lower, upper, max_iters not rejected by name (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.motion.rrt_extend": "10 bad values of nodes, parents, q_target, is_free not rejected by name (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.motion.segment_is_free": "5 bad values of is_free, q0, q1 not rejected by name (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.motion.shortcut": "6 bad values of path, is_free, iters not rejected by name (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.motion.steer": "2 bad values of q_near, q_target not rejected by name (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.motion.time_parametrize": "7 bad values of path, v_max, a_max, stop_at_waypoints not rejected by name (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.object_cloud.ObjectCloud": "2 bad values (silent) of name (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.pick_place.GraspMotion": "14 bad values (nonfinite, silent) of tcp, to_pre, approach, ... (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.pick_place.PickPlacePlan": "7 bad values (silent) of grasp, place, candidate_index (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.pick_place.PlaceMotion": "15 bad values (nonfinite, silent) of tcp, transfer, descend, ... (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.pick_place.plan_grasp_motion": "15 bad values (ignored, other, unnamed) of pw, q_start, rng, ... (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.pick_place.plan_pick_and_place": "25 bad values (other, silent, unnamed) of pw, candidates, place_poses, ... (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.pick_place.plan_place_motion": "22 bad values (ignored, other, unnamed) of pw, q_start, held, ... (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.reachability.ArmReachability": "6 bad values (silent, unnamed) of obstacles, table_half_extents, margin, ... (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.reachability.hull_body": "9 bad values (other, silent, unnamed) of p, client (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_example.Placement": "7 bad values (silent, unnamed) of name, down_face, blocked_faces (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_example.effector_actions": "11 bad values (other, unnamed) of plan, grasps, placements (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_example.feasibility_table": "7 bad values (other) of block, grasps, placements (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_example.fig22_placements": "1 bad values (other) of block (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_example.grasp_feasible": "9 bad values (other) of block, grasp, placement (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_example.grasp_points": "6 bad values (other) of block, grasp (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_example.most_probable_regrasp_sequence": "1 bad values (unnamed) of table (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_example.neighbour_poses": "6 bad values (other) of block, placement (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_example.placement_pose": "6 bad values (other) of block, placement (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_example.plan_probability": "8 bad values (other, silent, unnamed) of plan, grasp_prob, place_prob (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_example.regrasp_needed": "1 bad values (ignored) of table (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_example.shortest_regrasp_sequence": "1 bad values (ignored) of table (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_example.table_text": "8 bad values (silent, unnamed) of grasp_names, place_names (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_example.temporary_placements": "3 bad values (other) of block (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_planner.Goal": "18 bad values (nonfinite, silent) of object_index, transform, cost (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_planner.PlannerSettings": "25 bad values (nonfinite, silent) of n_grasps, n_temporary, half_angle, ... (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_planner.RegraspPlan": "70 bad values (ignored, silent) of found, object_index, goal, ... (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_planner.Scene": "5 bad values (silent) of base_pose, fixed_obstacles (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_planner.plan_regrasp": "17 bad values (nonfinite, other, unnamed) of obj, goals, cost, ... (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_planner.plan_scene": "22 bad values (nonfinite, other, silent, unnamed) of objects, goals, cost, ... (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_samplers.GraspSamples": "13 bad values (nonfinite, silent) of poses, contacts (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_samplers.PlaceSamples": "13 bad values (nonfinite, silent) of transforms, support (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_samplers.SupportFace": "20 bad values (nonfinite, silent) of normal, vertices, margin (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_samplers.antipodal_pairs": "2 bad values (ignored, silent) of half_angle, min_width (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_samplers.grasp_contacts": "24 bad values (ignored, other, silent, unnamed) of poses, normals, half_angle, ... (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_samplers.grasp_pose": "22 bad values (ignored, nonfinite, silent, unnamed) of p_left, p_right, angle, ... (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_samplers.place_on_face": "10 bad values (ignored, nonfinite, silent, unnamed) of yaw, table_z (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_samplers.sample_grasps": "13 bad values (ignored, other, silent, unnamed) of n_samples, half_angle, pairs, ... (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_samplers.sample_temporary_places": "8 bad values (ignored, nonfinite, other, silent, unnamed) of n_samples, faces, min_margin, ... (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.regrasp_samplers.support_faces": "1 bad values (silent) of min_margin (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.search.SearchResult": "23 bad values (ignored, silent) of steps, cost, expanded, ... (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.search.exhaustive_search": "8 bad values (ignored, nonfinite, unnamed) of feasible, max_steps (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.search.heuristic_tables": "2 bad values (unnamed) of feasible (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.search.is_valid_plan": "16 bad values (ignored, other, silent, unnamed) of steps, feasible, kinds (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.search.plan_cost": "18 bad values (ignored, other, silent, unnamed) of steps, grasp_costs, place_costs (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.search.regrasp_search": "6 bad values (ignored, unnamed) of feasible, use_heuristic, max_expansions (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.shape_checks.antipodal_on_shape": "4 bad values (ignored, other, silent) of poses, half_angle, hand, ... (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.shape_checks.place_contacts": "2 bad values (silent) of X, tol (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.shape_checks.stable_at": "2 bad values (ignored) of X, tol (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.shape_checks.stable_on_table": "2 bad values (ignored, silent) of tol, margin (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.uncertainty_costs.MonteCarloCost": "1 bad values (silent) of half_angle (module of the ch09 chapter work, left to its owner)",
    "pptutor.planning.uncertainty_costs.SuccessPredictionCost": "2 bad values (silent) of grasp_net, place_net (module of the ch09 chapter work, left to its owner)",
    "pptutor.rl.descriptor_qnet.DescriptorQNetwork": "14 bad values of n_places, shape, channels, conv not rejected by name (module of the ch07 chapter work, left to its owner)",
    "pptutor.rl.descriptor_qnet.ExperienceDatabase": "6 bad values of image_shape not rejected by name (module of the ch07 chapter work, left to its owner)",
    "pptutor.rl.descriptor_qnet.fit_labels": "10 bad values of net, db, n_steps, batch, optimizer, n_threads not rejected by name (module of the ch07 chapter work, left to its owner)",
    "pptutor.rl.descriptor_qnet.label_database": "8 bad values of net, db, batch, n_threads not rejected by name (module of the ch07 chapter work, left to its owner)",
    "pptutor.rl.dqn.DQNResult": "25 bad values of network, returns, losses, steps, settings not rejected by name (module of the ch07 chapter work, left to its owner)",
    "pptutor.rl.dqn.ReplayMemory": "2 bad values of capacity, obs_dim not rejected by name (module of the ch07 chapter work, left to its owner)",
    "pptutor.rl.dqn.dqn_targets": "3 bad values of rewards, next_q not rejected by name (module of the ch07 chapter work, left to its owner)",
    "pptutor.rl.dqn.linear_epsilon": "1 bad values of over not rejected by name (module of the ch07 chapter work, left to its owner)",
    "pptutor.rl.dqn.mlp_q_network": "8 bad values of obs_dim, n_actions, hidden, seed not rejected by name (module of the ch07 chapter work, left to its owner)",
    "pptutor.rl.dqn.set_deterministic": "2 bad values of n_threads, seed not rejected by name (module of the ch07 chapter work, left to its owner)",
    "pptutor.rl.dqn.train_dqn": "15 bad values of env, n_episodes, batch, target_every, capacity, hidden, warmup, n_threads not rejected by name (module of the ch07 chapter work, left to its owner)",
    "pptutor.viz.antipodal2d.Exploration": "1 bad values (silent) of half_angle",
    "pptutor.viz.antipodal2d.explore_grasp": "1 bad values (silent) of half_angle",
    "pptutor.viz.hsa_images.draw_decision": "1 bad values (unnamed) of axes",
    "pptutor.viz.hsa_images.draw_level": "2 bad values (silent) of image",
    "pptutor.viz.hsa_images.draw_views": "2 bad values (silent) of images, titles",
    "pptutor.viz.meshcat_view.cloud_scene": "2 bad values (silent) of points, grasp_colors",
    "pptutor.viz.meshcat_view.colors_by_normal": "1 bad values (silent) of normals",
    "pptutor.viz.meshcat_view.tabletop_scene": "3 bad values (silent, unnamed) of cloud, colors, grasp_colors",
    "pptutor.viz.pegs_attention.attention_frames": "1 bad values (unnamed) of pegs",
    "pptutor.viz.pegs_attention.attention_widget": "1 bad values (unnamed) of pegs",
    "pptutor.viz.pegs_attention.plot_attention": "1 bad values (unnamed) of pegs",
    "pptutor.viz.pegs_attention.plot_attention_frame": "2 bad values (silent) of pegs, disks",
    "pptutor.viz.problem2d.draw_cone": "3 bad values (silent, unnamed) of color",
    "pptutor.viz.problem2d.draw_grasp": "1 bad values (silent) of half_angle",
    "pptutor.viz.problem2d.finish": "1 bad values (ignored) of margin",
    "pptutor.viz.regrasp_block.draw_box": "3 bad values (silent, unnamed) of color",
    "pptutor.viz.regrasp_block.plan_views": "2 bad values (silent, unnamed) of grasps, plan",
    "pptutor.viz.regrasp_plots.draw_gq_model": "1 bad values (ignored) of half_angle",
    "pptutor.viz.regrasp_plots.draw_height_map": "6 bad values (ignored, other, unnamed) of packer, goals, objects",
    "pptutor.viz.results_table.ResultsTable": "5 bad values (silent, unnamed) of header, rows",
    "pptutor.viz.rl_plots.curve_band": "1 bad values (silent) of returns",
    "pptutor.viz.rl_plots.plot_band": "2 bad values (unnamed) of runs, color",
    "pptutor.viz.rl_plots.plot_grid": "2 bad values (silent, unnamed) of cmap, fmt",
    "pptutor.viz.rl_plots.plot_learning_curves": "1 bad values (silent) of optimum",
    "pptutor.viz.rl_plots.plot_q_bars": "2 bad values (silent, unnamed) of q_star, labels",
    "pptutor.viz.rl_plots.seed_spread": "1 bad values (silent) of runs",
    "pptutor.viz.ur5_plots.arm_polyline": "1 bad values (unnamed) of base_pose",
    "pptutor.viz.ur5_plots.draw_arm": "5 bad values (ignored, unnamed) of base_pose, color, label",
    "pptutor.viz.ur5_plots.plot_cloud_views": "2 bad values (silent, unnamed) of points, labels",
    "pptutor.viz.ur5_plots.plot_cylinder_fit": "9 bad values (ignored, other, unnamed) of points, est",
    "pptutor.viz.ur5_plots.plot_filmstrip": "4 bad values (other, unnamed) of frames, fig",
    "pptutor.viz.ur5_plots.plot_grasp_candidates": "2 bad values (ignored, silent) of points, poses",
    "pptutor.viz.ur5_plots.plot_ik_solutions": "1 bad values (other) of fig",
    "pptutor.viz.ur5_plots.reachability_grid": "2 bad values (silent) of height",
    "pptutor.viz.ur5_replay.episode_animation": "5 bad values (other, silent) of result, fps, objects",
    "pptutor.viz.ur5_replay.episode_objects": "3 bad values (other) of result",
}

#: callables without a valid call in the suite yet -> why
KNOWN_UNCOVERED: dict[str, str] = {
}


def _packages() -> list[str]:
    return list(fe.PACKAGES)


def _describe(rows: list[dict]) -> str:
    lines = []
    for r in rows[:40]:
        what = f"{r.get('type', '')}: {r.get('message', '')}" if r.get("type") else r.get("message", "")
        lines.append(f"  {r['callable']}({r['param']}={r['mutation']}) -> {r['outcome']} {what[:140]}")
    if len(rows) > 40:
        lines.append(f"  ... and {len(rows) - 40} more")
    return "\n".join(lines)


@pytest.mark.parametrize("package", _packages())
def test_public_api_rejects_bad_input_by_name(package, tmp_path):
    modules = [m for m in fe.public_modules((package,))]
    folder = OUT if MODE == "full" else tmp_path
    folder.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONHASHSEED="0", TQDM_DISABLE="1")
    proc = subprocess.run(fe.worker_command(modules, MODE, SEED, folder), env=env, capture_output=True,
                          text=True, timeout=WORKER_TIMEOUT.get(MODE, 3600), cwd=ROOT)
    assert proc.returncode == 0, proc.stderr[-3000:]
    rows: list[dict] = []
    for m in modules:
        data = json.loads((folder / f"{m}.json").read_text())
        assert data["done"], f"worker for {m} did not finish"
        rows += data["records"]

    uncovered = [r for r in rows if r["outcome"] == "uncovered" and r["callable"] not in KNOWN_UNCOVERED]
    assert not uncovered, "public callables without a working valid call (add a strategy or an example " \
                          "to tests/fuzz_examples.py):\n" + _describe(uncovered)

    bad = [r for r in rows if r["outcome"] not in fe.PASSING | {"valid", "declared", "skipped", "uncovered"}]
    new = [r for r in bad if r["callable"] not in KNOWN_FAILURES]
    assert not new, "bad input not rejected by name:\n" + _describe(new)

    if MODE == "full":
        failing = {r["callable"] for r in bad}
        fixed = sorted(c for c in KNOWN_FAILURES if c.startswith(f"pptutor.{package}") and c not in failing
                       and any(r["callable"] == c for r in rows))
        assert not fixed, f"remove from KNOWN_FAILURES, these pass now: {fixed}"
        now_covered = sorted(c for c in KNOWN_UNCOVERED if c.startswith(f"pptutor.{package}")
                             and any(r["callable"] == c and r["outcome"] == "valid" for r in rows))
        assert not now_covered, f"remove from KNOWN_UNCOVERED, these have a valid call now: {now_covered}"


def test_declarations_name_real_parameters_and_classes():
    """Every ``@accepts`` declaration names a parameter of its callable and a known bad-value class."""
    import inspect
    problems = []
    for m in fe.public_modules():
        for qualname, obj in fe.public_callables(m):
            for (param, kind), reason in fe.declared(obj).items():
                params = inspect.signature(obj).parameters
                if param not in params or kind not in fe.CLASSES or not reason.strip():
                    problems.append(f"{qualname}: {param}={kind} ({reason!r})")
    assert not problems, problems


def test_known_lists_name_existing_callables():
    """The known-failure and uncovered lists and the examples name callables that exist."""
    sys.path.insert(0, str(ROOT / "tests"))
    import fuzz_examples as ex
    existing = {q for m in fe.public_modules() for q, _ in fe.public_callables(m)}
    stale = sorted((set(KNOWN_FAILURES) | set(KNOWN_UNCOVERED) | set(ex.EXAMPLES) | set(ex.SKIP)
                    | set(ex.SLOW)) - existing)
    assert not stale, f"entries for callables that no longer exist (renamed or moved?): {stale}"
