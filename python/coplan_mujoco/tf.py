"""``/tf`` for the MuJoCo world node, through Cyclone DDS's Python binding.

rclpy needs a message package to publish a type, and the registries' Jazzy wheels have no
``tf2_msgs``. So ``tf2_msgs/msg/TFMessage`` is declared here from its .msg definitions, with the
DDS names ROS 2 uses (``pkg::msg::dds_::Type_``), and written on ``rt/tf`` by a Cyclone DDS
participant of the node's process, on the same domain, reliable, volatile, depth 100 (the QoS
table of docs/ros2.md): on the wire it is what any ROS 2 node publishing ``/tf`` sends, so
``ros2 topic echo /tf`` and tf2 listeners on any RMW read it.
"""

from dataclasses import dataclass, field

from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import float64, int32, sequence, uint32


@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32 = 0
    nanosec: uint32 = 0


@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time = field(default_factory=Time)
    frame_id: str = ""


@dataclass
class Vector3(IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@dataclass
class Quaternion(IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0
    w: float64 = 1.0


@dataclass
class Transform(IdlStruct, typename="geometry_msgs::msg::dds_::Transform_"):
    translation: Vector3 = field(default_factory=Vector3)
    rotation: Quaternion = field(default_factory=Quaternion)


@dataclass
class TransformStamped(IdlStruct, typename="geometry_msgs::msg::dds_::TransformStamped_"):
    header: Header = field(default_factory=Header)
    child_frame_id: str = ""
    transform: Transform = field(default_factory=Transform)


@dataclass
class TFMessage(IdlStruct, typename="tf2_msgs::msg::dds_::TFMessage_"):
    transforms: sequence[TransformStamped] = field(default_factory=list)


class TfWriter:
    """A Cyclone DDS writer of ``rt/tf`` on `domain`."""

    def __init__(self, domain):
        from cyclonedds.core import Policy, Qos
        from cyclonedds.domain import DomainParticipant
        from cyclonedds.pub import DataWriter
        from cyclonedds.topic import Topic
        from cyclonedds.util import duration

        self.dp = DomainParticipant(domain)
        qos = Qos(Policy.Reliability.Reliable(duration(milliseconds=100)),
                  Policy.Durability.Volatile, Policy.History.KeepLast(100))
        self.writer = DataWriter(self.dp, Topic(self.dp, "rt/tf", TFMessage, qos=qos), qos=qos)

    def send(self, stamp, frame, transforms):
        """Writes one TFMessage: `transforms` are (child frame, (x, y, z), (qx, qy, qz, qw))."""
        sec, nsec = stamp
        head = Header(stamp=Time(sec=sec, nanosec=nsec), frame_id=frame)
        self.writer.write(TFMessage(transforms=[
            TransformStamped(header=head, child_frame_id=child,
                             transform=Transform(translation=Vector3(*xyz),
                                                 rotation=Quaternion(*q)))
            for child, xyz, q in transforms]))
