"""Runs `ros/coplan/launch/coplan.launch.py` against a stand-in for ros2 launch's API (`launch`,
`launch.actions`, `launch.substitutions`: only what the file uses), with launch arguments given
as `name:=value`, and prints the commands it would start as one JSON list of
{"name", "cmd"}. `ros2 launch` itself is not on PyPI; this checks the file's logic, and the
test then runs the commands.
"""

import importlib.util
import json
import sys
import types


class LaunchDescription:
    def __init__(self, entities):
        self.entities = entities


class DeclareLaunchArgument:
    def __init__(self, name, default_value="", description=""):
        self.name, self.default_value, self.description = name, default_value, description


class ExecuteProcess:
    def __init__(self, cmd, name=None, output=None):
        self.cmd, self.name, self.output = cmd, name, output


class OpaqueFunction:
    def __init__(self, function):
        self.function = function


class LaunchConfiguration:
    def __init__(self, name):
        self.name = name

    def perform(self, context):
        return context[self.name]


def stub():
    launch = types.ModuleType("launch")
    launch.LaunchDescription = LaunchDescription
    actions = types.ModuleType("launch.actions")
    actions.DeclareLaunchArgument = DeclareLaunchArgument
    actions.ExecuteProcess = ExecuteProcess
    actions.OpaqueFunction = OpaqueFunction
    subs = types.ModuleType("launch.substitutions")
    subs.LaunchConfiguration = LaunchConfiguration
    launch.actions, launch.substitutions = actions, subs
    sys.modules.update({"launch": launch, "launch.actions": actions, "launch.substitutions": subs})


def main():
    path, overrides = sys.argv[1], sys.argv[2:]
    stub()
    spec = importlib.util.spec_from_file_location("coplan_launch", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    desc = mod.generate_launch_description()
    context = {e.name: e.default_value for e in desc.entities if isinstance(e, DeclareLaunchArgument)}
    for o in overrides:
        name, _, value = o.partition(":=")
        if name not in context:
            sys.exit(f"unknown launch argument {name}")
        context[name] = value
    procs = []
    for e in desc.entities:
        if isinstance(e, OpaqueFunction):
            procs.extend(e.function(context))
    print(json.dumps([{"name": p.name, "cmd": [str(c) for c in p.cmd]} for p in procs]))


if __name__ == "__main__":
    main()
