"""The segmenter's pipeline over a recorded bag, without DDS (``volmap segment-bag IN OUT``).

OUT is a new MCAP bag with every topic of IN (same log times, same offered QoS) plus
``/volmap/labels`` (``output.topic``): one PointCloud2 per cycle, fields of
:data:`volmap_ros.pipeline.OUTPUT_DTYPE`, frame ``vehicle_frame``. It runs exactly what the node
runs: the same input checks (:func:`volmap_ros.arrivals.admit_cloud`) and the same grouping
(:class:`volmap_ros.sync.StreamGrouper`: the node's grouper with the bag's log time as the
clock), so a cycle's stamp
(the earliest header stamp of its clouds) and content are those the node publishes when the bag
is replayed into it. A cycle is written at the log time at which the node would run it: that of
the cloud that completed it, or its timeout deadline.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import os
import time
from typing import Any, Callable, Iterator

import numpy as np

from volmap_ros.arrivals import admit_cloud, INPUT_COUNTERS
from volmap_ros.config import ConfigError
from volmap_ros.pipeline import output_points, SegmentationResult, VolMapPipeline
from volmap_ros.stamps import stamp_to_ns
from volmap_ros.sync import CloudGrouper, Group, StreamGrouper


@dataclass
class Cycle:
    """One segmented cycle of a bag (what the node publishes for it).

    Attributes:
        stamp_ns: header stamp of the labels message (earliest stamp of the group's clouds).
        log_time_ns: the bag time at which it was run.
        points: (N,) OUTPUT_DTYPE labelled cloud.
        result: the pipeline's full result (timings, missing sensors, cell classes).
        group: the grouped clouds.
    """

    stamp_ns: int
    log_time_ns: int
    points: np.ndarray
    result: SegmentationResult
    group: Group


@dataclass
class SegmentBagReport:
    """What a run over a bag did."""

    cycles: int = 0
    complete: int = 0
    partial: int = 0
    messages: int = 0
    points: int = 0
    missing: dict[str, int] = field(default_factory=dict)
    problems: dict[str, int] = field(default_factory=dict)
    sync: dict[str, int] = field(default_factory=dict)
    stage_ms: dict[str, float] = field(default_factory=dict)
    skipped_topics: list[str] = field(default_factory=list)
    damage: str | None = None
    wall_s: float = 0.0

    def summary(self) -> str:
        stages = ', '.join(f'{k} {v / max(self.cycles, 1):.1f}' for k, v in self.stage_ms.items())
        dropped = {k: v for k, v in {**self.problems, **self.sync}.items()
                   if v and (k in INPUT_COUNTERS or k.startswith('dropped') or k == 'resets')}
        return (f'{self.cycles} cycles ({self.complete} complete, {self.partial} partial, '
                f'missing {self.missing or "none"}), {self.points / max(self.cycles, 1):.0f} '
                f'points/cycle, {self.messages} messages copied, in {self.wall_s:.1f} s; '
                f'mean ms per cycle: {stages}; dropped {dropped or "nothing"}')


class BagSegmenter:
    """Feeds a bag's sensor clouds through admission, grouping and the pipeline."""

    def __init__(self, pipeline: VolMapPipeline) -> None:
        self.pipeline = pipeline
        self.config = pipeline.config
        self.stream = StreamGrouper(CloudGrouper.from_config(self.config))
        self.sensor_of_topic = {s.topic: s.name for s in self.config.sensors}
        self.report = SegmentBagReport()
        self.problem_log: list[tuple[str, str]] = []

    def _cycle(self, group: Group, log_time_ns: int) -> Cycle:
        clouds = {name: item.points for name, item in group.clouds.items()}
        result = self.pipeline.segment(clouds)
        result.timings_ms = {'decode': sum(i.decode_ms for i in group.clouds.values()),
                             **result.timings_ms}
        report = self.report
        report.cycles += 1
        report.points += len(result.points)
        if group.complete:
            report.complete += 1
        else:
            report.partial += 1
        for name in result.missing_sensors:
            report.missing[name] = report.missing.get(name, 0) + 1
        for stage, ms in result.timings_ms.items():
            report.stage_ms[stage] = report.stage_ms.get(stage, 0.0) + ms
        return Cycle(group.stamp_ns, log_time_ns, output_points(result), result, group)

    def _cycles(self, ready: list[tuple[Group, int]]) -> Iterator[Cycle]:
        for group, log_time_ns in ready:
            yield self._cycle(group, log_time_ns)

    def feed(self, topic: str, log_time_ns: int, msg: Any) -> Iterator[Cycle]:
        """One message of the bag (log-time order) -> the cycles that ran up to it.

        Cycles due by timeout before ``log_time_ns`` come first; then, for a sensor cloud, the
        cycle it completes (if any).
        """
        name = self.sensor_of_topic.get(topic)
        if name is None:
            yield from self._cycles(self.stream.due(log_time_ns))
            return
        admission = admit_cloud(self.pipeline, name, msg)
        for kind, count in admission.counts.items():
            self.report.problems[kind] = self.report.problems.get(kind, 0) + count
        self.problem_log.extend((topic, text) for _kind, text in admission.problems)
        if admission.item is None:
            yield from self._cycles(self.stream.due(log_time_ns))
            return
        yield from self._cycles(self.stream.add(name, stamp_to_ns(msg.header.stamp),
                                                admission.item, log_time_ns))

    def finish(self) -> Iterator[Cycle]:
        """The cycles still pending at the end of the bag (at their deadlines)."""
        yield from self._cycles(self.stream.finish())
        self.report.sync = dict(self.stream.grouper.counters)


def segment_bag(in_path: str | os.PathLike, out_path: str | os.PathLike,
                pipeline: VolMapPipeline, *, labels_topic: str | None = None,
                on_cycle: Callable[[Cycle], None] | None = None, progress: bool = False,
                overwrite: bool = False, salvage: bool = False) -> SegmentBagReport:
    """Copy bag ``in_path`` to a new bag ``out_path`` and add the labels of every cycle.

    The input is checked (readable, CRCs, rig topics) and the output place too before anything
    is written; OUT appears only when complete (:class:`volmap_ros.bagio.BagWriter`).

    Args:
        in_path: a bag: a rosbag2 bag folder or a bare .mcap file
            (:func:`volmap_ros.bagio.check_bag_path`).
        out_path: the new bag folder (must not exist unless ``overwrite``; never the input).
        pipeline: the pipeline to run (its config gives the rig, sync and output topic).
        labels_topic: the topic to add (default ``output.topic``); an existing topic of that
            name in the input is not copied (it is replaced).
        on_cycle: called with each :class:`Cycle` (for the tests, the demo, evaluation).
        progress: show a progress bar on stderr.
        overwrite: replace an existing ``out_path`` (once the new bag is complete).
        salvage: segment what can be read of a damaged input (sound chunks up to the damage)
            instead of failing; ``report.damage`` then says what was lost.

    Returns:
        the report; its ``skipped_topics`` lists input topics of message types this machine's
        typestore does not know (not copied).

    Raises:
        BagFormatError: the input is missing, unreadable or (without ``salvage``) damaged.
        OutputError: OUT exists (without ``overwrite``), is the input, or cannot be written.
        ConfigError: no rig topic has a message in the input.
    """
    from volmap_ros.bagio import (bag_topics, check_output, iter_messages, make_header,
                                  offered_qos, open_writer, ReadStatus, typestore)
    from volmap_ros.pointcloud import rosbags_cloud
    from volmap_ros.progress import progress_bar

    config = pipeline.config
    labels_topic = labels_topic or config.output.topic
    start = time.perf_counter()
    topics = bag_topics(in_path, salvage=salvage)
    check_output(out_path, overwrite, inputs=[in_path])
    if not any(topics.get(s.topic, ('', 0))[1] for s in config.sensors):
        raise ConfigError(f'{in_path}: none of the rig topics {[s.topic for s in config.sensors]}'
                          f' has a message in the bag; its topics: {sorted(topics)}')
    known = typestore().types
    skipped = sorted(t for t, (msgtype, _count) in topics.items() if msgtype not in known)
    copied = [t for t in topics if t not in skipped and t != labels_topic]
    offered = offered_qos(in_path, salvage=salvage)
    segmenter = BagSegmenter(pipeline)
    total = sum(topics[t][1] for t in copied)
    status = ReadStatus()
    with open_writer(out_path, overwrite=overwrite) as writer, progress_bar(
            total=total, unit='msg', enabled=progress, desc='segment-bag') as bar:
        for topic in copied:
            writer.add_topic(topic, topics[topic][0], offered.get(topic))
        writer.add_topic(labels_topic, 'sensor_msgs/msg/PointCloud2')

        def write(cycles: Iterator[Cycle]) -> None:
            for cycle in cycles:
                header = make_header(cycle.stamp_ns, config.vehicle_frame)
                writer.write(labels_topic, cycle.log_time_ns,
                             rosbags_cloud(cycle.points, header, typestore()))
                if on_cycle is not None:
                    on_cycle(cycle)

        for message in iter_messages(in_path, copied, salvage=salvage, status=status):
            write(segmenter.feed(message.topic, message.log_time_ns, message.msg))
            writer.write(message.topic, message.log_time_ns, message.msg)
            segmenter.report.messages += 1
            bar.update(1)
        write(segmenter.finish())
    report = segmenter.report
    report.skipped_topics = skipped
    report.damage = status.damage
    report.wall_s = time.perf_counter() - start
    return report
