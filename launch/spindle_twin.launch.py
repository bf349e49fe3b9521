"""The spindle twin, its condition monitor and the MCAP recorder, on a ROS 2 install with
``launch`` (not installable from PyPI: start the console scripts by hand otherwise, see the
README)::

    ros2 launch rotor_bearing_sim spindle_twin.launch.py [params_file:=FILE] [output:=run.mcap]
        [wait_for_subscribers:=1] [monitor:=true] [live:=false]

The nodes read ``params_file`` (its ``spindle_sim:``, ``spindle_monitor:`` and
``mcap_recorder:`` sections, or ``/**``); the default is the shipped grinding spindle. The
recorder records the twin's topics and the monitor's (its statuses on /diagnostics); the
twin holds its time at 0 until each of its topics has ``wait_for_subscribers`` subscribers
(default 1: the recorder's), so the recording starts at t = 0. Set it to 0 if the recorder's
``topics`` leave some of the twin's topics out. ``monitor:=false`` leaves the condition
monitor (``spindle_monitor`` on the housing accelerometers) out. ``live:=true`` adds the
Foxglove live view ``spindle_live`` (its ``spindle_live:`` section: host, port; default
ws://127.0.0.1:8765; needs the ``live`` extra, foxglove-sdk).
"""
import os

from ament_index_python.packages import get_package_share_directory
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from launch import LaunchDescription


def generate_launch_description():
    share = get_package_share_directory("rotor_bearing_sim")
    params = LaunchConfiguration("params_file")
    return LaunchDescription([
        DeclareLaunchArgument(
            "params_file", default_value=os.path.join(share, "config", "grinding_spindle.yaml"),
            description="ROS 2 parameters file for the twin (and the monitor, the "
                        "recorder)"),
        DeclareLaunchArgument(
            "wait_for_subscribers", default_value="1",
            description="the twin starts once each of its topics has this many subscribers"),
        DeclareLaunchArgument(
            "output", default_value="",
            description="MCAP file or directory of the recording "
                        "('' = ./spindle_<UTC time>.mcap)"),
        DeclareLaunchArgument(
            "monitor", default_value="true",
            description="run the condition monitor spindle_monitor on the accelerometers"),
        DeclareLaunchArgument(
            "live", default_value="false",
            description="serve the topics to Foxglove over WebSocket (spindle_live, default "
                        "ws://127.0.0.1:8765)"),
        Node(package="rotor_bearing_sim", executable="spindle_sim", name="spindle_sim",
             parameters=[params,
                         {"wait_for_subscribers": LaunchConfiguration("wait_for_subscribers")}],
             output="screen"),
        Node(package="rotor_bearing_sim", executable="spindle_monitor", name="spindle_monitor",
             parameters=[params], output="screen",
             condition=IfCondition(LaunchConfiguration("monitor"))),
        Node(package="rotor_bearing_sim", executable="spindle_live", name="spindle_live",
             parameters=[params], output="screen",
             condition=IfCondition(LaunchConfiguration("live"))),
        Node(package="rotor_bearing_sim", executable="mcap_recorder", name="mcap_recorder",
             parameters=[params, {"output": LaunchConfiguration("output")}], output="screen"),
    ])
