"""pptutor.perception: depth images -> registered cloud -> segments -> shape primitives or completed shapes.

Modules (one line each; chapters that use them):

* ``sensing`` -- the registered two-view cloud of an environment observation (ch. 06-10);
* ``segmentation`` -- :class:`Segment` per object; ground truth from the renderer's ids (ch. 06-09);
* ``primitives`` -- cylinders (bottles, pegs), disks (coasters) and boxes fitted to visible points,
  the shape-primitives method of chapter 06;
* ``cylinder_fit`` -- k-means segments and an MLESAC cylinder, Table 4.1's shape-primitives baseline (ch. 07);
* ``workspace`` -- the part of a scene cloud perception must explain, fixtures cut out (ch. 10);
* ``pointnet``, ``instance_segmentation``, ``completion``, ``success_prediction``, ``uncertainty``,
  ``scene_perception``, ``training``, ``learned_models`` -- learned segmentation and shape completion
  with uncertainty, the SP networks, sampling from the uncertainty, and their trainers (ch. 10).

Point normals and descriptors live in :mod:`pptutor.geometry`.
"""
