"""pptutor.grasping: grasp candidates and grasp pose detection (Gualtieri 2021, Sec. 2.2, 4.1.1, Alg 4.1).

* :mod:`~pptutor.grasping.grasp2d` -- candidates on 2D polygons: sampling, antipodal labels, GQ ranking;
* :mod:`~pptutor.grasping.hand` -- the parallel-jaw hand as boxes (closing region, fingers, palm);
* :mod:`~pptutor.grasping.sampler` -- step 1 of detection: hand poses sampled on a cloud;
* :mod:`~pptutor.grasping.labels` -- ground-truth labels from the complete surface;
* :mod:`~pptutor.grasping.dataset` -- labelled descriptors from simulated tabletop scenes;
* :mod:`~pptutor.grasping.classifier` -- step 2: a small CNN (torch) that scores candidates;
* :mod:`~pptutor.grasping.detector` -- sample, describe, classify, end to end.
"""
