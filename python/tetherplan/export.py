"""Taking a flight to the vehicles: Crazyflie high-level-commander trajectories and ROS 2 bags.

Both read a flight directory (what ``tetherplan fly --out DIR`` writes): the Crazyflie tables
come from its exact polynomial pieces (``trajectory_pieces.csv``), the bag from its planned path
(``path.json``) and its sampled trajectory (``trajectory.csv``). ``docs/vehicles.md`` says how to
upload and fly them.
"""

from __future__ import annotations

import json
import os
import pathlib
from dataclasses import dataclass

import numpy as np

from . import pieces as _pieces
from ._files import read_csv_table

# ---- Crazyflie ------------------------------------------------------------------------------

#: Bytes of one piece in the firmware's trajectory memory: ``struct poly4d { float p[4][8];
#: float duration; }`` (crazyflie-firmware src/modules/interface/pptraj.h), 33 floats.
POLY4D_BYTES = (4 * _pieces.ORDER + 1) * 4
#: The high-level commander's trajectory memory (TRAJECTORY_MEMORY_SIZE in
#: src/modules/src/crtp_commander_high_level.c): 31 pieces.
TRAJECTORY_MEMORY_BYTES = 4096
#: define_trajectory's piece count is a uint8_t.
MAX_PIECES = 255
#: The longest piece written (s). The uncompressed poly4d stores its duration as a float without a
#: cap; the firmware's compressed format stores it as uint16 milliseconds, so 65.535 s is the
#: longest duration every trajectory format of the firmware holds.
MAX_PIECE_DURATION_S = 65.535
#: The header of the uav_trajectories CSV format (Duration, then 8 coefficients of x, y, z, yaw).
CRAZYFLIE_HEADER = ",".join(["Duration", *_pieces.coefficient_names(("x", "y", "z", "yaw"))])


@dataclass
class CrazyflieTable:
    """One UAV's trajectory in the uav_trajectories layout."""

    rows: np.ndarray  #: (P, 33): Duration, x^0..x^7, y^0..y^7, z^0..z^7, yaw^0..yaw^7 (all 0)
    planned_pieces: int  #: pieces of the planned trajectory, before splitting

    @property
    def bytes(self) -> int:
        """Bytes the pieces take in the trajectory memory."""
        return len(self.rows) * POLY4D_BYTES

    def csv_text(self) -> str:
        """The CSV: CRAZYFLIE_HEADER and one row per piece, 17 significant digits."""
        lines = [CRAZYFLIE_HEADER]
        lines += [",".join(repr(float(v)) for v in row) for row in self.rows]
        return "\n".join(lines) + "\n"

    def float32_deviation_m(self, samples_per_piece: int = 50) -> float:
        """The largest distance between the positions evaluated in float32 arithmetic from float32
        coefficients (as the firmware does) and in double from the same rows (m)."""
        tau = np.linspace(0.0, 1.0, samples_per_piece)[None, :] * self.rows[:, :1]  # (P, S)
        c = _pieces.coefficients(self.rows[:, :_pieces.COLUMNS])  # (P, 3, 8)
        exact = _pieces.horner(c[:, :, None, :], tau[:, None, :])  # (P, 3, S)
        rounded = _pieces.horner(c[:, :, None, :].astype(np.float32),
                                 tau[:, None, :].astype(np.float32))
        return float(np.linalg.norm(rounded - exact, axis=1).max())


def crazyflie_table(pieces, max_piece_duration_s: float = MAX_PIECE_DURATION_S) -> CrazyflieTable:
    """The Crazyflie rows of one UAV's (P, 25) pieces, longer pieces split (exactly re-expanded)
    into parts of at most ``max_piece_duration_s``; yaw is not planned, its coefficients are 0."""
    pieces = _pieces.as_pieces(pieces)
    split = _pieces.split(pieces, max_piece_duration_s)
    rows = np.hstack([split, np.zeros((len(split), _pieces.ORDER))])
    return CrazyflieTable(rows=rows, planned_pieces=len(pieces))


def memory_problem(table: CrazyflieTable, memory_bytes: int = TRAJECTORY_MEMORY_BYTES) -> str:
    """Why the table does not fit one Crazyflie ("" when it does), naming the numbers."""
    n = len(table.rows)
    if table.bytes > memory_bytes:
        return (f"{n} pieces × {POLY4D_BYTES} bytes = {table.bytes} bytes, more than the "
                f"{memory_bytes}-byte trajectory memory ({memory_bytes // POLY4D_BYTES} pieces "
                f"fit)")
    if n > MAX_PIECES:
        return f"{n} pieces, more than the {MAX_PIECES} one trajectory definition holds"
    return ""


def load_flight_pieces(flight_dir) -> list:
    """UAV 1's and UAV 2's (P, 25) pieces from ``flight_dir/trajectory_pieces.csv``."""
    path = check_flight_dir(flight_dir) / _pieces.PIECES_CSV
    if not path.is_file():
        raise ValueError(f"{path} is missing: the flight directory holds no trajectory (the "
                         f"flight plan was invalid) or was written before 'tetherplan fly' wrote "
                         f"{_pieces.PIECES_CSV}; fly it again")
    return _pieces.load_csv(path)


def check_flight_dir(flight_dir) -> pathlib.Path:
    """``flight_dir`` as a path, after checking it is a directory.
    :raises ValueError: naming the problem."""
    flight_dir = pathlib.Path(flight_dir)
    if not flight_dir.exists():
        raise ValueError(f"{flight_dir}: no such flight directory")
    if not flight_dir.is_dir():
        raise ValueError(f"{flight_dir}: not a directory (give the directory that "
                         f"'tetherplan fly --out' wrote)")
    return flight_dir


# ---- ROS 2 ----------------------------------------------------------------------------------

#: The typestores a bag may be written with (rosbags.typesys.Stores member names).
ROS_DISTROS = {"humble": "ROS2_HUMBLE", "jazzy": "ROS2_JAZZY"}
#: rosbag2 storage plugins (rosbags.rosbag2.StoragePlugin member names).
STORAGES = {"mcap": "MCAP", "sqlite3": "SQLITE3"}
PATH_TYPE = "nav_msgs/msg/Path"
TRAJECTORY_TYPE = "trajectory_msgs/msg/MultiDOFJointTrajectory"


def planned_path_topic(uav: int) -> str:
    return f"/uav{uav}/planned_path"


def trajectory_topic(uav: int) -> str:
    return f"/uav{uav}/trajectory"


def load_trajectory_csv(flight_dir) -> dict:
    """``{column: (N,) array}`` of ``flight_dir/trajectory.csv`` (t, x1 … az2)."""
    path = check_flight_dir(flight_dir) / "trajectory.csv"
    if not path.is_file():
        raise ValueError(f"{path} is missing: the flight directory holds no trajectory (the "
                         f"flight plan was invalid)")
    expected = ["t"] + [f"{q}{axis}{uav}" for uav in (1, 2) for q in ("", "v", "a")
                        for axis in "xyz"]
    table = read_csv_table(path, expected, "trajectory.csv")
    if table.shape[1:] != (len(expected),) or len(table) < 2 or not np.isfinite(table).all():
        raise ValueError(f"{path}: expected at least 2 finite rows of {len(expected)} values, got "
                         f"shape {table.shape}")
    return {name: table[:, i] for i, name in enumerate(expected)}


def load_planned_path(flight_dir) -> dict:
    """``{"scenario": name, "uav1": (N, 3), "uav2": (N, 3)}`` of ``flight_dir/path.json``."""
    path = check_flight_dir(flight_dir) / "path.json"
    if not path.is_file():
        raise ValueError(f"{path} is missing: not a flight directory")
    try:
        data = json.loads(path.read_text())
        planned = {"scenario": str(data.get("scenario", ""))}
        for uav in ("uav1", "uav2"):
            planned[uav] = np.asarray(data[uav], dtype=np.float64).reshape(-1, 3)
    except (ValueError, KeyError, TypeError) as error:
        raise ValueError(f"{path}: not a solved path JSON ({error})") from None
    if len(planned["uav1"]) < 2 or len(planned["uav1"]) != len(planned["uav2"]):
        raise ValueError(f"{path}: not a solved path JSON (status {data.get('status')!r})")
    return planned


def _duration(typestore, seconds: float):
    sec, nanosec = divmod(int(round(seconds * 1e9)), 10**9)
    return typestore.types["builtin_interfaces/msg/Duration"](sec=sec, nanosec=nanosec)


def _messages(typestore, flight_dir, frame_id: str) -> list:
    """``[(topic, msgtype, message)]``: per UAV the planned path and the sampled trajectory."""
    t = typestore.types
    header = t["std_msgs/msg/Header"](stamp=t["builtin_interfaces/msg/Time"](sec=0, nanosec=0),
                                      frame_id=frame_id)
    identity = t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)
    vector, point = t["geometry_msgs/msg/Vector3"], t["geometry_msgs/msg/Point"]
    zero = vector(x=0.0, y=0.0, z=0.0)

    def pose(p):
        return t["geometry_msgs/msg/PoseStamped"](header=header, pose=t["geometry_msgs/msg/Pose"](
            position=point(*map(float, p)), orientation=identity))

    def twist(v):
        return t["geometry_msgs/msg/Twist"](linear=vector(*map(float, v)), angular=zero)

    def sample(time, p, v, a):
        return t["trajectory_msgs/msg/MultiDOFJointTrajectoryPoint"](
            transforms=[t["geometry_msgs/msg/Transform"](translation=vector(*map(float, p)),
                                                         rotation=identity)],
            velocities=[twist(v)], accelerations=[twist(a)],
            time_from_start=_duration(typestore, float(time)))

    planned, samples = load_planned_path(flight_dir), load_trajectory_csv(flight_dir)
    messages = []
    for uav in (1, 2):
        poses = [pose(p) for p in planned[f"uav{uav}"]]
        messages.append((planned_path_topic(uav), PATH_TYPE,
                         t[PATH_TYPE](header=header, poses=poses)))
        p, v, a = (np.stack([samples[f"{q}{axis}{uav}"] for axis in "xyz"], axis=1)
                   for q in ("", "v", "a"))
        points = [sample(*row) for row in zip(samples["t"], p, v, a, strict=True)]
        messages.append((trajectory_topic(uav), TRAJECTORY_TYPE,
                         t[TRAJECTORY_TYPE](header=header, joint_names=[f"uav{uav}"],
                                            points=points)))
    return messages


def write_rosbag(flight_dir, bag_dir, storage: str = "mcap", distro: str = "humble",
                 frame_id: str = "world") -> list:
    """Writes a rosbag2 directory ``bag_dir`` (which must not exist) of the flight: per UAV a
    ``nav_msgs/msg/Path`` of the planned waypoints on /uavN/planned_path and the sampled
    trajectory as ``trajectory_msgs/msg/MultiDOFJointTrajectory`` on /uavN/trajectory, one
    message each, all stamped 0 (the plan has no wall-clock time: ``time_from_start`` carries
    the timing). Returns ``[(topic, msgtype)]``."""
    try:
        from rosbags.rosbag2 import StoragePlugin, Writer
        from rosbags.typesys import Stores, get_typestore
    except ImportError as error:
        raise ValueError(f"writing a rosbag needs the rosbags package (pip install "
                         f"'tetherplan[rosbag]' or rosbags): {error}") from None

    typestore = get_typestore(getattr(Stores, ROS_DISTROS[distro]))
    messages = _messages(typestore, flight_dir, frame_id)
    with Writer(bag_dir, version=Writer.VERSION_LATEST,
                storage_plugin=getattr(StoragePlugin, STORAGES[storage])) as writer:
        for topic, msgtype, message in messages:
            connection = writer.add_connection(topic, msgtype, typestore=typestore)
            writer.write(connection, 0, typestore.serialize_cdr(message, msgtype))
    return [(topic, msgtype) for topic, msgtype, _ in messages]


def flatten_into(directory: pathlib.Path, sub: pathlib.Path) -> None:
    """Moves the files of ``sub`` (a directory inside ``directory``) into ``directory`` and
    removes ``sub``."""
    for entry in sub.iterdir():
        os.rename(entry, directory / entry.name)
    sub.rmdir()


__all__ = ["CRAZYFLIE_HEADER", "CrazyflieTable", "MAX_PIECE_DURATION_S", "POLY4D_BYTES",
           "TRAJECTORY_MEMORY_BYTES", "crazyflie_table", "load_flight_pieces", "memory_problem",
           "write_rosbag"]
