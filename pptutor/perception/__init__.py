"""pptutor.perception: depth images -> registered cloud -> segments -> fitted shape primitives.

Modules (one line each; chapters that use them):

* ``sensing`` -- the registered two-view cloud of an environment observation (ch. 06-10);
* ``segmentation`` -- :class:`Segment` per object; ground truth from the renderer's ids for now (ch. 06-09);
* ``primitives`` -- cylinders (bottles, pegs), disks (coasters) and boxes fitted to visible points,
  the shape-primitives method (ch. 06, 07).

Point normals and descriptors live in :mod:`pptutor.geometry`; learned segmentation and
shape completion with uncertainty come later in the course.
"""
