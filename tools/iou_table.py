"""Print per-class IoU % of evaluate JSON files as a markdown table: iou_table.py DIR..."""

import json
from pathlib import Path
import sys

SOURCES = ('choose', 'tracking_val', 'more_val', 'kitti_object', 'semantickitti',
           'squeezeseg')


def main() -> None:
    classes = None
    rows = []
    for folder in sys.argv[1:]:
        for source in SOURCES:
            path = Path(folder) / f'{source}.json'
            if not path.is_file():
                continue
            doc = json.loads(path.read_text())
            classes = classes or doc['class_names']
            cells = ['n/a' if doc['iou'][c] is None else f'{100 * doc["iou"][c]:.1f}'
                     for c in classes]
            rows.append(f'| {Path(folder).name} | {source} | ' + ' | '.join(cells)
                        + f' | {doc["points"]:,} |')
    print('| model | source | ' + ' | '.join(classes or []) + ' | points |')
    print('| --- | --- |' + ' --- |' * (len(classes or []) + 1))
    print('\n'.join(rows))


if __name__ == '__main__':
    main()
