"""``volmap check-bag BAG``: message counts per topic, time range and CRC status of a bag.

Reads every record of every MCAP file of the bag, checks every CRC it carries (chunks, data
section, summary) and decodes every sound message. Exit status: 0 for a sound bag, 1 when it is
damaged (truncated, a CRC mismatch, an undecodable message), 2 when it cannot be read at all.
"""

from __future__ import annotations

import argparse

from volmap_ros.stamps import NS_PER_S


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('bag', metavar='BAG', help='rosbag2 bag folder')
    parser.add_argument('--no-decode', action='store_true',
                        help='check the records and CRCs only, do not deserialise messages')


def run(args: argparse.Namespace) -> int:
    from volmap_ros.bagio import bag_files, bag_topics, typestore
    from volmap_ros.errors import clip_text
    from volmap_ros.mcap_check import IntegrityReport, scan_mcap

    files = bag_files(args.bag)
    store = typestore()
    report = IntegrityReport()
    undecodable: list[str] = []

    def decode(topic: str, msgtype: str, log_time: int, raw: bytes) -> None:
        if args.no_decode or msgtype not in store.types:
            return
        try:
            store.deserialize_cdr(raw, msgtype)
        except Exception as error:  # noqa: BLE001 - any failure of a message is damage
            if len(undecodable) < 20:
                undecodable.append(f'{topic} at log time {log_time}: undecodable '
                                   f'({clip_text(str(error))})')

    for mcap in files:
        scan_mcap(mcap, report, decode)
    try:
        expected = bag_topics(args.bag)
    except Exception as error:  # noqa: BLE001 - the summary itself may be the damage
        expected = {}
        report.problems.append(f'summary unreadable: {error}')
    for topic, (_type, count) in expected.items():
        if report.counts.get(topic, 0) != count:
            report.problems.append(f'{topic}: {report.counts.get(topic, 0)} messages readable, '
                                   f'the summary lists {count}')
    report.problems.extend(undecodable)
    width = max((len(t) for t in report.counts), default=5)
    print(f'{args.bag}: {len(files)} file(s), {report.chunks} chunks '
          f'({report.crc_chunks} with CRC)')
    for topic, count in sorted(report.counts.items()):
        print(f'  {topic:<{width}}  {count:>7}  {report.types.get(topic, "")}')
    if report.start_ns is not None:
        span = (report.end_ns - report.start_ns) / NS_PER_S
        print(f'time {report.start_ns / NS_PER_S:.9f} .. {report.end_ns / NS_PER_S:.9f} '
              f'({span:.3f} s), {sum(report.counts.values())} messages')
    crc = 'bad' if report.problems else report.crc
    print(f'CRC: {crc}' + (' (bag written without CRCs: corruption would go unnoticed)'
                           if crc == 'absent' else ''))
    for problem in report.problems:
        print(f'DAMAGED: {problem}')
    return 1 if report.problems else 0
