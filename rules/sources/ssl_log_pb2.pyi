from google.protobuf.internal import containers as _containers
from google.protobuf.internal import enum_type_wrapper as _enum_type_wrapper
from google.protobuf import descriptor as _descriptor
from google.protobuf import message as _message
from typing import ClassVar as _ClassVar, Iterable as _Iterable, Mapping as _Mapping, Optional as _Optional, Union as _Union

DESCRIPTOR: _descriptor.FileDescriptor

class Team(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
    __slots__ = ()
    UNKNOWN: _ClassVar[Team]
    YELLOW: _ClassVar[Team]
    BLUE: _ClassVar[Team]
UNKNOWN: Team
YELLOW: Team
BLUE: Team

class SSL_DetectionBall(_message.Message):
    __slots__ = ("confidence", "area", "x", "y", "z")
    CONFIDENCE_FIELD_NUMBER: _ClassVar[int]
    AREA_FIELD_NUMBER: _ClassVar[int]
    X_FIELD_NUMBER: _ClassVar[int]
    Y_FIELD_NUMBER: _ClassVar[int]
    Z_FIELD_NUMBER: _ClassVar[int]
    confidence: float
    area: int
    x: float
    y: float
    z: float
    def __init__(self, confidence: _Optional[float] = ..., area: _Optional[int] = ..., x: _Optional[float] = ..., y: _Optional[float] = ..., z: _Optional[float] = ...) -> None: ...

class SSL_DetectionRobot(_message.Message):
    __slots__ = ("confidence", "robot_id", "x", "y", "orientation")
    CONFIDENCE_FIELD_NUMBER: _ClassVar[int]
    ROBOT_ID_FIELD_NUMBER: _ClassVar[int]
    X_FIELD_NUMBER: _ClassVar[int]
    Y_FIELD_NUMBER: _ClassVar[int]
    ORIENTATION_FIELD_NUMBER: _ClassVar[int]
    confidence: float
    robot_id: int
    x: float
    y: float
    orientation: float
    def __init__(self, confidence: _Optional[float] = ..., robot_id: _Optional[int] = ..., x: _Optional[float] = ..., y: _Optional[float] = ..., orientation: _Optional[float] = ...) -> None: ...

class SSL_DetectionFrame(_message.Message):
    __slots__ = ("frame_number", "t_capture", "t_sent", "camera_id", "balls", "robots_yellow", "robots_blue")
    FRAME_NUMBER_FIELD_NUMBER: _ClassVar[int]
    T_CAPTURE_FIELD_NUMBER: _ClassVar[int]
    T_SENT_FIELD_NUMBER: _ClassVar[int]
    CAMERA_ID_FIELD_NUMBER: _ClassVar[int]
    BALLS_FIELD_NUMBER: _ClassVar[int]
    ROBOTS_YELLOW_FIELD_NUMBER: _ClassVar[int]
    ROBOTS_BLUE_FIELD_NUMBER: _ClassVar[int]
    frame_number: int
    t_capture: float
    t_sent: float
    camera_id: int
    balls: _containers.RepeatedCompositeFieldContainer[SSL_DetectionBall]
    robots_yellow: _containers.RepeatedCompositeFieldContainer[SSL_DetectionRobot]
    robots_blue: _containers.RepeatedCompositeFieldContainer[SSL_DetectionRobot]
    def __init__(self, frame_number: _Optional[int] = ..., t_capture: _Optional[float] = ..., t_sent: _Optional[float] = ..., camera_id: _Optional[int] = ..., balls: _Optional[_Iterable[_Union[SSL_DetectionBall, _Mapping]]] = ..., robots_yellow: _Optional[_Iterable[_Union[SSL_DetectionRobot, _Mapping]]] = ..., robots_blue: _Optional[_Iterable[_Union[SSL_DetectionRobot, _Mapping]]] = ...) -> None: ...

class SSL_GeometryFieldSize(_message.Message):
    __slots__ = ("field_length", "field_width", "goal_width", "goal_depth", "boundary_width", "penalty_area_depth", "penalty_area_width", "center_circle_radius")
    FIELD_LENGTH_FIELD_NUMBER: _ClassVar[int]
    FIELD_WIDTH_FIELD_NUMBER: _ClassVar[int]
    GOAL_WIDTH_FIELD_NUMBER: _ClassVar[int]
    GOAL_DEPTH_FIELD_NUMBER: _ClassVar[int]
    BOUNDARY_WIDTH_FIELD_NUMBER: _ClassVar[int]
    PENALTY_AREA_DEPTH_FIELD_NUMBER: _ClassVar[int]
    PENALTY_AREA_WIDTH_FIELD_NUMBER: _ClassVar[int]
    CENTER_CIRCLE_RADIUS_FIELD_NUMBER: _ClassVar[int]
    field_length: int
    field_width: int
    goal_width: int
    goal_depth: int
    boundary_width: int
    penalty_area_depth: int
    penalty_area_width: int
    center_circle_radius: int
    def __init__(self, field_length: _Optional[int] = ..., field_width: _Optional[int] = ..., goal_width: _Optional[int] = ..., goal_depth: _Optional[int] = ..., boundary_width: _Optional[int] = ..., penalty_area_depth: _Optional[int] = ..., penalty_area_width: _Optional[int] = ..., center_circle_radius: _Optional[int] = ...) -> None: ...

class SSL_GeometryData(_message.Message):
    __slots__ = ("field",)
    FIELD_FIELD_NUMBER: _ClassVar[int]
    field: SSL_GeometryFieldSize
    def __init__(self, field: _Optional[_Union[SSL_GeometryFieldSize, _Mapping]] = ...) -> None: ...

class SSL_WrapperPacket(_message.Message):
    __slots__ = ("detection", "geometry")
    DETECTION_FIELD_NUMBER: _ClassVar[int]
    GEOMETRY_FIELD_NUMBER: _ClassVar[int]
    detection: SSL_DetectionFrame
    geometry: SSL_GeometryData
    def __init__(self, detection: _Optional[_Union[SSL_DetectionFrame, _Mapping]] = ..., geometry: _Optional[_Union[SSL_GeometryData, _Mapping]] = ...) -> None: ...

class Referee(_message.Message):
    __slots__ = ("packet_timestamp", "stage", "stage_time_left", "command", "command_counter", "command_timestamp", "yellow", "blue", "designated_position", "blue_team_on_positive_half")
    class Stage(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
        __slots__ = ()
        NORMAL_FIRST_HALF_PRE: _ClassVar[Referee.Stage]
        NORMAL_FIRST_HALF: _ClassVar[Referee.Stage]
        NORMAL_HALF_TIME: _ClassVar[Referee.Stage]
        NORMAL_SECOND_HALF_PRE: _ClassVar[Referee.Stage]
        NORMAL_SECOND_HALF: _ClassVar[Referee.Stage]
        EXTRA_TIME_BREAK: _ClassVar[Referee.Stage]
        EXTRA_FIRST_HALF_PRE: _ClassVar[Referee.Stage]
        EXTRA_FIRST_HALF: _ClassVar[Referee.Stage]
        EXTRA_HALF_TIME: _ClassVar[Referee.Stage]
        EXTRA_SECOND_HALF_PRE: _ClassVar[Referee.Stage]
        EXTRA_SECOND_HALF: _ClassVar[Referee.Stage]
        PENALTY_SHOOTOUT_BREAK: _ClassVar[Referee.Stage]
        PENALTY_SHOOTOUT: _ClassVar[Referee.Stage]
        POST_GAME: _ClassVar[Referee.Stage]
    NORMAL_FIRST_HALF_PRE: Referee.Stage
    NORMAL_FIRST_HALF: Referee.Stage
    NORMAL_HALF_TIME: Referee.Stage
    NORMAL_SECOND_HALF_PRE: Referee.Stage
    NORMAL_SECOND_HALF: Referee.Stage
    EXTRA_TIME_BREAK: Referee.Stage
    EXTRA_FIRST_HALF_PRE: Referee.Stage
    EXTRA_FIRST_HALF: Referee.Stage
    EXTRA_HALF_TIME: Referee.Stage
    EXTRA_SECOND_HALF_PRE: Referee.Stage
    EXTRA_SECOND_HALF: Referee.Stage
    PENALTY_SHOOTOUT_BREAK: Referee.Stage
    PENALTY_SHOOTOUT: Referee.Stage
    POST_GAME: Referee.Stage
    class Command(int, metaclass=_enum_type_wrapper.EnumTypeWrapper):
        __slots__ = ()
        HALT: _ClassVar[Referee.Command]
        STOP: _ClassVar[Referee.Command]
        NORMAL_START: _ClassVar[Referee.Command]
        FORCE_START: _ClassVar[Referee.Command]
        PREPARE_KICKOFF_YELLOW: _ClassVar[Referee.Command]
        PREPARE_KICKOFF_BLUE: _ClassVar[Referee.Command]
        PREPARE_PENALTY_YELLOW: _ClassVar[Referee.Command]
        PREPARE_PENALTY_BLUE: _ClassVar[Referee.Command]
        DIRECT_FREE_YELLOW: _ClassVar[Referee.Command]
        DIRECT_FREE_BLUE: _ClassVar[Referee.Command]
        INDIRECT_FREE_YELLOW: _ClassVar[Referee.Command]
        INDIRECT_FREE_BLUE: _ClassVar[Referee.Command]
        TIMEOUT_YELLOW: _ClassVar[Referee.Command]
        TIMEOUT_BLUE: _ClassVar[Referee.Command]
        GOAL_YELLOW: _ClassVar[Referee.Command]
        GOAL_BLUE: _ClassVar[Referee.Command]
        BALL_PLACEMENT_YELLOW: _ClassVar[Referee.Command]
        BALL_PLACEMENT_BLUE: _ClassVar[Referee.Command]
    HALT: Referee.Command
    STOP: Referee.Command
    NORMAL_START: Referee.Command
    FORCE_START: Referee.Command
    PREPARE_KICKOFF_YELLOW: Referee.Command
    PREPARE_KICKOFF_BLUE: Referee.Command
    PREPARE_PENALTY_YELLOW: Referee.Command
    PREPARE_PENALTY_BLUE: Referee.Command
    DIRECT_FREE_YELLOW: Referee.Command
    DIRECT_FREE_BLUE: Referee.Command
    INDIRECT_FREE_YELLOW: Referee.Command
    INDIRECT_FREE_BLUE: Referee.Command
    TIMEOUT_YELLOW: Referee.Command
    TIMEOUT_BLUE: Referee.Command
    GOAL_YELLOW: Referee.Command
    GOAL_BLUE: Referee.Command
    BALL_PLACEMENT_YELLOW: Referee.Command
    BALL_PLACEMENT_BLUE: Referee.Command
    class TeamInfo(_message.Message):
        __slots__ = ("name", "score", "red_cards", "yellow_card_times", "yellow_cards", "timeouts", "timeout_time", "goalkeeper", "max_allowed_bots")
        NAME_FIELD_NUMBER: _ClassVar[int]
        SCORE_FIELD_NUMBER: _ClassVar[int]
        RED_CARDS_FIELD_NUMBER: _ClassVar[int]
        YELLOW_CARD_TIMES_FIELD_NUMBER: _ClassVar[int]
        YELLOW_CARDS_FIELD_NUMBER: _ClassVar[int]
        TIMEOUTS_FIELD_NUMBER: _ClassVar[int]
        TIMEOUT_TIME_FIELD_NUMBER: _ClassVar[int]
        GOALKEEPER_FIELD_NUMBER: _ClassVar[int]
        MAX_ALLOWED_BOTS_FIELD_NUMBER: _ClassVar[int]
        name: str
        score: int
        red_cards: int
        yellow_card_times: _containers.RepeatedScalarFieldContainer[int]
        yellow_cards: int
        timeouts: int
        timeout_time: int
        goalkeeper: int
        max_allowed_bots: int
        def __init__(self, name: _Optional[str] = ..., score: _Optional[int] = ..., red_cards: _Optional[int] = ..., yellow_card_times: _Optional[_Iterable[int]] = ..., yellow_cards: _Optional[int] = ..., timeouts: _Optional[int] = ..., timeout_time: _Optional[int] = ..., goalkeeper: _Optional[int] = ..., max_allowed_bots: _Optional[int] = ...) -> None: ...
    class Point(_message.Message):
        __slots__ = ("x", "y")
        X_FIELD_NUMBER: _ClassVar[int]
        Y_FIELD_NUMBER: _ClassVar[int]
        x: float
        y: float
        def __init__(self, x: _Optional[float] = ..., y: _Optional[float] = ...) -> None: ...
    PACKET_TIMESTAMP_FIELD_NUMBER: _ClassVar[int]
    STAGE_FIELD_NUMBER: _ClassVar[int]
    STAGE_TIME_LEFT_FIELD_NUMBER: _ClassVar[int]
    COMMAND_FIELD_NUMBER: _ClassVar[int]
    COMMAND_COUNTER_FIELD_NUMBER: _ClassVar[int]
    COMMAND_TIMESTAMP_FIELD_NUMBER: _ClassVar[int]
    YELLOW_FIELD_NUMBER: _ClassVar[int]
    BLUE_FIELD_NUMBER: _ClassVar[int]
    DESIGNATED_POSITION_FIELD_NUMBER: _ClassVar[int]
    BLUE_TEAM_ON_POSITIVE_HALF_FIELD_NUMBER: _ClassVar[int]
    packet_timestamp: int
    stage: Referee.Stage
    stage_time_left: int
    command: Referee.Command
    command_counter: int
    command_timestamp: int
    yellow: Referee.TeamInfo
    blue: Referee.TeamInfo
    designated_position: Referee.Point
    blue_team_on_positive_half: bool
    def __init__(self, packet_timestamp: _Optional[int] = ..., stage: _Optional[_Union[Referee.Stage, str]] = ..., stage_time_left: _Optional[int] = ..., command: _Optional[_Union[Referee.Command, str]] = ..., command_counter: _Optional[int] = ..., command_timestamp: _Optional[int] = ..., yellow: _Optional[_Union[Referee.TeamInfo, _Mapping]] = ..., blue: _Optional[_Union[Referee.TeamInfo, _Mapping]] = ..., designated_position: _Optional[_Union[Referee.Point, _Mapping]] = ..., blue_team_on_positive_half: bool = ...) -> None: ...

class Vector2(_message.Message):
    __slots__ = ("x", "y")
    X_FIELD_NUMBER: _ClassVar[int]
    Y_FIELD_NUMBER: _ClassVar[int]
    x: float
    y: float
    def __init__(self, x: _Optional[float] = ..., y: _Optional[float] = ...) -> None: ...

class Vector3(_message.Message):
    __slots__ = ("x", "y", "z")
    X_FIELD_NUMBER: _ClassVar[int]
    Y_FIELD_NUMBER: _ClassVar[int]
    Z_FIELD_NUMBER: _ClassVar[int]
    x: float
    y: float
    z: float
    def __init__(self, x: _Optional[float] = ..., y: _Optional[float] = ..., z: _Optional[float] = ...) -> None: ...

class RobotId(_message.Message):
    __slots__ = ("id", "team")
    ID_FIELD_NUMBER: _ClassVar[int]
    TEAM_FIELD_NUMBER: _ClassVar[int]
    id: int
    team: Team
    def __init__(self, id: _Optional[int] = ..., team: _Optional[_Union[Team, str]] = ...) -> None: ...

class TrackedBall(_message.Message):
    __slots__ = ("pos", "vel")
    POS_FIELD_NUMBER: _ClassVar[int]
    VEL_FIELD_NUMBER: _ClassVar[int]
    pos: Vector3
    vel: Vector3
    def __init__(self, pos: _Optional[_Union[Vector3, _Mapping]] = ..., vel: _Optional[_Union[Vector3, _Mapping]] = ...) -> None: ...

class TrackedRobot(_message.Message):
    __slots__ = ("robot_id", "pos", "orientation", "vel")
    ROBOT_ID_FIELD_NUMBER: _ClassVar[int]
    POS_FIELD_NUMBER: _ClassVar[int]
    ORIENTATION_FIELD_NUMBER: _ClassVar[int]
    VEL_FIELD_NUMBER: _ClassVar[int]
    robot_id: RobotId
    pos: Vector2
    orientation: float
    vel: Vector2
    def __init__(self, robot_id: _Optional[_Union[RobotId, _Mapping]] = ..., pos: _Optional[_Union[Vector2, _Mapping]] = ..., orientation: _Optional[float] = ..., vel: _Optional[_Union[Vector2, _Mapping]] = ...) -> None: ...

class TrackedFrame(_message.Message):
    __slots__ = ("frame_number", "timestamp", "balls", "robots")
    FRAME_NUMBER_FIELD_NUMBER: _ClassVar[int]
    TIMESTAMP_FIELD_NUMBER: _ClassVar[int]
    BALLS_FIELD_NUMBER: _ClassVar[int]
    ROBOTS_FIELD_NUMBER: _ClassVar[int]
    frame_number: int
    timestamp: float
    balls: _containers.RepeatedCompositeFieldContainer[TrackedBall]
    robots: _containers.RepeatedCompositeFieldContainer[TrackedRobot]
    def __init__(self, frame_number: _Optional[int] = ..., timestamp: _Optional[float] = ..., balls: _Optional[_Iterable[_Union[TrackedBall, _Mapping]]] = ..., robots: _Optional[_Iterable[_Union[TrackedRobot, _Mapping]]] = ...) -> None: ...

class TrackerWrapperPacket(_message.Message):
    __slots__ = ("uuid", "source_name", "tracked_frame")
    UUID_FIELD_NUMBER: _ClassVar[int]
    SOURCE_NAME_FIELD_NUMBER: _ClassVar[int]
    TRACKED_FRAME_FIELD_NUMBER: _ClassVar[int]
    uuid: str
    source_name: str
    tracked_frame: TrackedFrame
    def __init__(self, uuid: _Optional[str] = ..., source_name: _Optional[str] = ..., tracked_frame: _Optional[_Union[TrackedFrame, _Mapping]] = ...) -> None: ...
