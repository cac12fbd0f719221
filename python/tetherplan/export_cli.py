"""``tetherplan export FLIGHT_DIR``: Crazyflie trajectory CSVs (--crazyflie) and a ROS 2 bag
(--rosbag) of a flown plan. Every output is written into a hidden temporary directory beside
it and renamed into place when complete (``_files.OutputDirectory``); an existing output is
replaced only with --force."""

from __future__ import annotations

import pathlib
import sys

from . import export
from ._files import OutputDirectory

EXIT_OK, EXIT_BAD_INPUT, EXIT_FAILED = 0, 1, 2


def _check_target(out: pathlib.Path, force: bool, option: str) -> None:
    if (out.exists() or out.is_symlink()) and not force:
        raise ValueError(f"{option} {out} exists; give --force to replace it")


def export_crazyflie(args) -> int:
    """Writes OUT_DIR/uav1.csv and uav2.csv, or nothing when either does not fit."""
    flight_pieces = export.load_flight_pieces(args.flight_dir)
    tables = [export.crazyflie_table(p, args.max_piece_duration) for p in flight_pieces]
    problems = [(uav, export.memory_problem(t, args.memory_bytes))
                for uav, t in enumerate(tables, start=1)]
    problems = [f"uav{uav}: {problem}" for uav, problem in problems if problem]
    if problems:
        print(f"tetherplan: the trajectory does not fit the Crazyflie: {'; '.join(problems)}; "
              f"nothing written", file=sys.stderr)
        return EXIT_FAILED
    out = pathlib.Path(args.crazyflie)
    with OutputDirectory(out) as outputs:
        for uav, table in enumerate(tables, start=1):
            (outputs.path / f"uav{uav}.csv").write_text(table.csv_text())
        outputs.commit()
    for uav, table in enumerate(tables, start=1):
        split = len(table.rows) - table.planned_pieces
        print(f"uav{uav}: {len(table.rows)} pieces ({table.planned_pieces} planned, {split} "
              f"added by splitting at {args.max_piece_duration:g} s), {table.bytes} of "
              f"{args.memory_bytes} bytes of trajectory memory, float32 evaluation within "
              f"{1e3 * table.float32_deviation_m():.3g} mm -> {out / f'uav{uav}.csv'}")
    return EXIT_OK


def export_rosbag(args) -> int:
    """Writes the bag directory OUT (metadata.yaml and OUT's name + .mcap or .db3)."""
    out = pathlib.Path(args.rosbag)
    with OutputDirectory(out) as outputs:
        # rosbags creates the bag directory itself and names its storage file after it.
        bag = outputs.path / out.name
        topics = export.write_rosbag(args.flight_dir, bag, storage=args.storage,
                                     distro=args.ros_distro, frame_id=args.frame_id)
        export.flatten_into(outputs.path, bag)
        outputs.commit()
    print(f"rosbag2 ({args.storage}, {args.ros_distro}): "
          + ", ".join(f"{topic} [{msgtype}]" for topic, msgtype in topics) + f" -> {out}/")
    return EXIT_OK


def cmd_export(args, interrupts) -> int:
    del interrupts  # nothing here blocks in the library
    if args.crazyflie is None and args.rosbag is None:
        raise ValueError("give --crazyflie OUT_DIR and/or --rosbag OUT")
    export.check_flight_dir(args.flight_dir)
    if not args.max_piece_duration > 0:
        raise ValueError(f"--max-piece-duration must be > 0 s, got {args.max_piece_duration:g}")
    if args.memory_bytes <= 0:
        raise ValueError(f"--memory-bytes must be > 0, got {args.memory_bytes}")
    for option, out in (("--crazyflie", args.crazyflie), ("--rosbag", args.rosbag)):
        if out is not None:
            _check_target(pathlib.Path(out), args.force, option)
    status = EXIT_OK
    if args.crazyflie is not None:
        status = export_crazyflie(args)
    if args.rosbag is not None and status == EXIT_OK:
        status = export_rosbag(args)
    return status


def add_parser(sub) -> None:
    parser = sub.add_parser(
        "export", help="write a flight's trajectories for Crazyflies and ROS 2",
        description="Exports a flight directory (from 'tetherplan fly --out DIR'). --crazyflie "
                    "writes OUT_DIR/uav1.csv and uav2.csv in the uav_trajectories format of the "
                    "Crazyflie high-level commander (Duration, then 8 coefficients of x, y, z "
                    "and yaw per piece, local time; yaw 0), splitting longer pieces, and "
                    "reports the bytes used of the trajectory memory. --rosbag writes a rosbag2 "
                    "directory with /uavN/planned_path (nav_msgs/msg/Path) and /uavN/trajectory "
                    "(trajectory_msgs/msg/MultiDOFJointTrajectory). See docs/vehicles.md. Exit "
                    "status: 0 written, 2 does not fit the trajectory memory (nothing written), "
                    "1 bad input (e.g. an existing output without --force).")
    parser.add_argument("flight_dir", metavar="FLIGHT_DIR", help="directory 'tetherplan fly' wrote")
    parser.add_argument("--crazyflie", metavar="OUT_DIR", help="write the Crazyflie CSVs here")
    parser.add_argument("--rosbag", metavar="OUT", help="write the rosbag2 directory here")
    parser.add_argument("--force", action="store_true", help="replace existing outputs")
    parser.add_argument("--max-piece-duration", type=float, default=export.MAX_PIECE_DURATION_S,
                        metavar="S", help="split Crazyflie pieces longer than this (s; default "
                                          f"{export.MAX_PIECE_DURATION_S:g}, the firmware's "
                                          "compressed-format limit)")
    parser.add_argument("--memory-bytes", type=int, default=export.TRAJECTORY_MEMORY_BYTES,
                        metavar="N", help="the Crazyflie's trajectory memory (bytes; default "
                                          f"{export.TRAJECTORY_MEMORY_BYTES})")
    parser.add_argument("--storage", choices=sorted(export.STORAGES), default="mcap",
                        help="rosbag2 storage (default mcap)")
    parser.add_argument("--ros-distro", choices=sorted(export.ROS_DISTROS), default="humble",
                        help="message definitions of this ROS 2 distribution (default humble)")
    parser.add_argument("--frame-id", default="world", help="frame_id of the messages "
                                                            "(default world)")
    parser.set_defaults(run=cmd_export)
