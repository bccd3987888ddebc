"""Training and evaluation of the network on labelled frames (:mod:`volmap_ros.data`):
``training`` (the loop, :class:`~volmap_ros.learning.training.TrainOptions`) and
``evaluation`` (per-class IoU on raw points through the pipeline)."""
