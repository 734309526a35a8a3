"""pptutor.sim: the simulators the course runs its robots in (pymunk 7 in 2D, pybullet in 3D).

* :mod:`~pptutor.sim.world2d` -- the 2D pick-and-place world of chapters 01 and 04 (pymunk);
* :mod:`~pptutor.sim.bullet` -- the one way the library imports pybullet, and client/body checks;
* :mod:`~pptutor.sim.tabletop` -- a pybullet table with objects placed alone or settled into clutter;
* :mod:`~pptutor.sim.camera` -- depth cameras: intrinsics, poses, depth images, world-frame clouds;
* :mod:`~pptutor.sim.gripper` -- a parallel-jaw gripper modelled on the Robotiq 2F-85 (Sec. 4.3);
* :mod:`~pptutor.sim.ur5_kinematics`, :mod:`~pptutor.sim.ur5_ik_batch` -- UR5 forward and closed-form
  inverse kinematics from the DH table (one pose, or many at once);
* :mod:`~pptutor.sim.ur5_urdf`, :mod:`~pptutor.sim.ur5` -- the UR5 with its gripper in a pybullet world.

Lengths are metres, angles radians, times seconds of simulated time.
"""
