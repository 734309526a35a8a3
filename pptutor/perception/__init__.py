"""pptutor.perception: depth images -> registered cloud -> segments -> fitted shape primitives.

Modules (one line each; chapters that use them):

* ``sensing`` -- the registered two-view cloud of an environment observation (ch. 06-10);
* ``segmentation`` -- :class:`Segment` per object; ground truth from the renderer's ids for now (ch. 06-09);
* ``primitives`` -- cylinders (bottles, pegs), disks (coasters) and boxes fitted to visible points,
  the shape-primitives method (ch. 06, 07).

Learned perception with uncertainty (ch. 10):

* ``workspace`` -- the cloud cropped to what perception must explain (table and fixtures out);
* ``instance_segmentation`` -- BoNet's interface (pmask, boxes, scores; U = row maximum), a small net;
* ``completion`` -- a small PCN with a second decoder for U-bar (within-beta probabilities);
* ``scene_perception`` -- learned / ground-truth-segment / no-completion perception of a scene;
* ``uncertainty`` -- shape samples from U and U-bar (Eqs 6.5-6.6) for the Monte Carlo cost;
* ``success_prediction`` -- the SP grasp and place networks and their descriptors;
* ``pointnet``, ``training``, ``learned_models`` -- building blocks, trainers, stored checkpoints.

Point normals and descriptors live in :mod:`pptutor.geometry`.
"""
