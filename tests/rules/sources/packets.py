"""SSL packets built in the league's format for the log and live-feed tests.

Positions are given in metres and written as the league writes them (millimetres in vision,
metres in the tracker).
"""

from __future__ import annotations

from rolecall.rules.sources import ssl_log_pb2 as pb


def detection(
    t: float,
    camera: int,
    robots: dict[tuple[str, int], tuple[float, float]],
    *,
    ball: tuple[float, float] | None = None,
    conf: float = 0.9,
) -> bytes:
    """A wrapper packet with one camera's detection frame (positions in metres → mm)."""
    w = pb.SSL_WrapperPacket()
    d = w.detection
    d.frame_number, d.t_capture, d.t_sent, d.camera_id = int(t * 60), t, t, camera
    for (color, rid), (x, y) in robots.items():
        lst = d.robots_yellow if color == "yellow" else d.robots_blue
        lst.add(confidence=conf, robot_id=rid, x=x * 1000, y=y * 1000, orientation=0.5)
    if ball is not None:
        d.balls.add(confidence=0.9, x=ball[0] * 1000, y=ball[1] * 1000)
    return w.SerializeToString()


def geometry(length: int = 12000, width: int = 9000, **extra: int) -> bytes:
    w = pb.SSL_WrapperPacket()
    f = w.geometry.field
    f.field_length, f.field_width, f.goal_width, f.goal_depth, f.boundary_width = (
        length,
        width,
        extra.get("goal_width", 1800),
        180,
        300,
    )
    f.penalty_area_depth = extra.get("penalty_area_depth", 1800)
    f.penalty_area_width = extra.get("penalty_area_width", 3600)
    f.center_circle_radius = 500
    return w.SerializeToString()


def referee(
    command: str,
    *,
    counter: int = 0,
    blue_positive: bool = True,
    yellow_keeper: int = 0,
    blue_keeper: int = 1,
    yellow_cards: int = 0,
    placement: tuple[float, float] | None = None,
) -> bytes:
    r = pb.Referee(
        packet_timestamp=1,
        stage=pb.Referee.NORMAL_FIRST_HALF,
        command=pb.Referee.Command.Value(command),
        command_counter=counter,
        command_timestamp=1,
        blue_team_on_positive_half=blue_positive,
    )
    for info, name, keeper in (
        (r.yellow, "Yellowstone", yellow_keeper),
        (r.blue, "Bluebirds", blue_keeper),
    ):
        info.name, info.score, info.goalkeeper = name, 0, keeper
        info.red_cards = info.yellow_cards = info.timeouts = info.timeout_time = 0
    for _ in range(yellow_cards):
        r.yellow.yellow_card_times.append(60_000_000)
    r.yellow.yellow_cards = yellow_cards
    if placement is not None:
        r.designated_position.x, r.designated_position.y = placement[0] * 1000, placement[1] * 1000
    return r.SerializeToString()


def tracker(
    t: float,
    robots: dict[tuple[str, int], tuple[float, float]],
    ball: tuple[float, float],
    *,
    uuid: str = "trk-1",
    name: str = "AutoRef A",
) -> bytes:
    p = pb.TrackerWrapperPacket(uuid=uuid, source_name=name)
    f = p.tracked_frame
    f.frame_number, f.timestamp = int(t * 60), t
    for (color, rid), (x, y) in robots.items():
        r = f.robots.add()
        r.robot_id.id, r.robot_id.team = rid, (pb.YELLOW if color == "yellow" else pb.BLUE)
        r.pos.x, r.pos.y, r.orientation = x, y, 0.25
        r.vel.x, r.vel.y = 1.0, 0.0
    b = f.balls.add()
    b.pos.x, b.pos.y, b.pos.z = ball[0], ball[1], 0.0
    return p.SerializeToString()


ROBOTS = {
    ("yellow", 0): (-5.5, 0.0),
    ("yellow", 3): (-2.0, 1.0),
    ("blue", 1): (5.5, 0.2),
    ("blue", 4): (1.0, -1.0),
}
