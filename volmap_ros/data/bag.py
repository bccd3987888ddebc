"""``bag:PATH``: simulated rosbag2 bags with ground truth (written by ``volmap simulate``)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Iterator, Sequence

from volmap_ros.config import VolMapConfig
from volmap_ros.data.frames import frame_from_scans, LabelledFrame


class SimulatedBags:
    """Frames with ground truth from bags written by ``volmap simulate`` (a file or folder)."""

    def __init__(self, config: VolMapConfig, paths: Sequence[str | os.PathLike],
                 salvage: bool = False) -> None:
        self.config = config
        self.paths = [Path(p) for p in paths]
        self.salvage = salvage
        self.damage: list[str] = []
        """What ``salvage`` read around: one line per damaged bag."""

    def __iter__(self) -> Iterator[LabelledFrame]:
        from volmap_ros.bagio import ReadStatus
        from volmap_ros.sim.bag import read_frames
        for path in self.paths:
            status = ReadStatus()
            for number, frame in enumerate(read_frames(path, self.config, salvage=self.salvage,
                                                       status=status)):
                yield frame_from_scans(self.config, frame, f'bag:{path.name}/{number}')
            if status.damage:
                self.damage.append(status.damage)
