"""Labelled frames for training and evaluation: one module per source, augmentation, cache,
and the torch dataset.

Every source yields :class:`LabelledFrame` objects (fused vehicle-frame points with a class per
point). A source is named by a spec ``KIND:ARGS`` (:data:`SOURCE_KINDS`):

* ``sim:SEEDS[:FRAMES]`` (:mod:`.sim`), ``bag:PATH`` (:mod:`.bag`), ``labelled:PATH``
  (:mod:`.labelled`), ``cache:PATH`` (:mod:`.cache`), ``toy:SEED[:FRAMES]`` (:mod:`.toy`);
* real scans: ``kitti:DIR[:IDS]`` (:mod:`.kitti`), ``semantickitti:DIR[:IDS]``
  (:mod:`.semantickitti`), ``squeezeseg:PATH`` (:mod:`.squeezeseg`).

This package imports no torch and no simulator until a source or :mod:`.dataset` needs them.
"""

from volmap_ros.data.frames import DataSourceError, LabelledFrame
from volmap_ros.data.sources import (DATA_HELP, load_sources, open_source, SOURCE_KINDS,
                                     SourceOptions)

__all__ = ['DATA_HELP', 'DataSourceError', 'LabelledFrame', 'SOURCE_KINDS', 'SourceOptions',
           'load_sources', 'open_source']
