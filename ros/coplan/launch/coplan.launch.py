"""Starts coplan's planner and, unless `sim:=false`, its simulated world.

    ros2 launch coplan coplan.launch.py scene:=/path/scene.json layout:=/path/layout.json
    ros2 launch coplan coplan.launch.py sim:=false scene:=... params:=/path/params.yaml

The nodes are the `coplan` binary (`coplan:=/path/to/coplan` if it is not on PATH). Every node
flag is a ROS parameter of the same name in the parameters file (`params:=`, default: the one
this package installs), and the launch arguments below are passed on as `-p` parameters.
"""

import os

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, ExecuteProcess, OpaqueFunction
from launch.substitutions import LaunchConfiguration


def _nodes(context):
    get = lambda name: LaunchConfiguration(name).perform(context)
    coplan = get("coplan")
    params = get("params")
    domain = get("domain")
    ros_args = ["--ros-args", "--params-file", params] if params else ["--ros-args"]
    common = ["--domain", domain] if domain else []
    planner = [coplan, "ros", "planner", *common]
    if get("scene"):
        planner += ["--scene", get("scene")]
    if get("layout"):
        planner += ["--layout", get("layout")]
    planner += ros_args + ["-p", f"policy:={get('policy')}"]
    sim_time = get("use_sim_time").lower() in ("true", "1", "yes")
    if sim_time:
        planner += ["-p", "use_sim_time:=true"]
    actions = [ExecuteProcess(cmd=planner, name="coplan_planner", output="screen")]
    if get("sim").lower() in ("true", "1", "yes") and get("layout"):
        sim = [coplan, "ros", "sim", "--layout", get("layout"), *common] + ros_args
        sim += ["-p", f"human:={get('human')}"]
        if sim_time:
            sim += ["-p", "use_sim_time:=true"]
        actions.append(ExecuteProcess(cmd=sim, name="coplan_sim", output="screen"))
    return actions


def generate_launch_description():
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    default_params = os.path.join(here, "config", "params.yaml")
    args = [
        ("coplan", "coplan", "the coplan binary"),
        ("scene", "", "scene JSON for mode 1 (instruction -> plan)"),
        ("layout", "", "task layout JSON for mode 2 and the simulated world"),
        ("params", default_params if os.path.exists(default_params) else "", "parameters YAML"),
        ("policy", "proposed", "mode-2 policy: proposed, noncoop or lookahead"),
        ("sim", "true", "also start the simulated world (needs layout)"),
        ("human", "rational-a", "simulated human: rational-a, rational-b, ambiguous, still"),
        ("use_sim_time", "false", "both nodes on the simulated time the sim publishes on /clock"),
        ("domain", "", "ROS domain id (default: ROS_DOMAIN_ID)"),
    ]
    return LaunchDescription(
        [DeclareLaunchArgument(n, default_value=d, description=h) for n, d, h in args]
        + [OpaqueFunction(function=_nodes)]
    )
