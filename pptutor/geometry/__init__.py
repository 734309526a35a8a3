"""pptutor.geometry: pure numpy geometry of grasps and placements (Gualtieri 2021, Ch. 2, Sec. 4.1, App. B).

* :mod:`~pptutor.geometry.transforms` -- 4x4 rigid transforms, rotations checked (App. B.1);
* :mod:`~pptutor.geometry.antipodal` -- friction cones, the antipodal condition (Def 2.4) and grasp
  quality; the course's named cone half-angles live here;
* :mod:`~pptutor.geometry.placement` -- stable placements on a plane (Def 2.5);
* :mod:`~pptutor.geometry.polygon2d` -- the same ideas for plane polygons (Sec. 2.2; chapters 01 and 04);
* :mod:`~pptutor.geometry.pointcloud` -- normals and principal curvature axes of a cloud (Sec. 4.1.1);
* :mod:`~pptutor.geometry.descriptors` -- pick descriptors: Trans, Crop and Proj (Def 4.1, App. B).

The lowest layer of the library: it imports only numpy, scipy and :mod:`pptutor.checks`.
"""
