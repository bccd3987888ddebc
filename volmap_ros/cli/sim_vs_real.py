"""``volmap sim-vs-real``: real KITTI scans held against simulated ones of the same sensor.

See :mod:`volmap_ros.learning.realism` for the statistics and the sources it reads.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from volmap_ros.cli.common import ArgumentError, check_output_rule, file_inputs, spec_inputs
from volmap_ros.config import load_preset
from volmap_ros.learning.realism import collect, format_report, real_scans, sim_scans


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('--preset', default='kitti', help='preset (one LiDAR), default kitti')
    parser.add_argument('--real', action='append', required=True,
                        help='real source: kitti:DIR[:IDS], semantickitti:DIR[:IDS] or '
                             'tracking:DIR[:SEQ[:IDS[:STRIDE]]] (repeatable)')
    parser.add_argument('--sim', default='sim:1-6:2', help='simulated source sim:SEEDS[:FRAMES]')
    parser.add_argument('--density', type=float, default=0.5, help='simulated traffic density')
    parser.add_argument('--no-ego-body', action='store_true',
                        help='the ego body does not occlude the rays (as for kitti.pt)')
    parser.add_argument('--realistic', action='store_true',
                        help='simulate with the KITTI HDL-64E model measured on real scans '
                             '(volmap_ros.sim.scene.kitti_scene: lasers, bonnet, intensity)')
    parser.add_argument('--json', help='write both sides statistics to this JSON file')


def scene_for(args: argparse.Namespace):
    """The SceneConfig of the simulated side."""
    from volmap_ros.sim.scene import kitti_scene, SceneConfig
    if getattr(args, 'realistic', False):
        return kitti_scene(density=args.density)
    return SceneConfig(density=args.density, ego_body=not args.no_ego_body)


def run(args: argparse.Namespace) -> int:
    check_output_rule({'--json': args.json},
                      spec_inputs('--real', args.real) + file_inputs(preset=args.preset))
    config = load_preset(args.preset)
    if len(config.sensors) != 1:
        raise ArgumentError(f'--preset {args.preset!r}: has {len(config.sensors)} sensors; it '
                            'needs one (the real scans are single-LiDAR KITTI scans)')
    real_stats = collect((s for spec in args.real for s in real_scans(spec, config)), config)
    sim_stats = collect(sim_scans(args.sim, config, scene_for(args)), config)
    print(format_report(real_stats, sim_stats, config.sensors[0].vertical_angles_deg))
    if args.json:
        Path(args.json).write_text(json.dumps({'real': real_stats, 'sim': sim_stats,
                                               'real_sources': args.real, 'sim_source': args.sim},
                                              indent=1))
    return 0
