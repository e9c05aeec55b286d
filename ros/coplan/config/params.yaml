# ROS 2 parameters for coplan's nodes, in the standard layout:
#   coplan ros planner --scene examples/scenes/paper-arena.json --ros-config examples/ros/params.yaml
#   coplan ros planner ... --ros-args --params-file examples/ros/params.yaml -p policy:=lookahead
# Every flag of a node is a parameter of the same name in snake_case; `/**` applies to all nodes.
/**:
  ros__parameters:
    frame: map
    height: 1.0
    topics:
      goal:
        name: /coplan/goal
        depth: 1
/coplan/planner:
  ros__parameters:
    policy: proposed
    evidence: raw
    query_cost: 10.0
    verify_cost: 1.0
    arrive_radius: 0.25
    human_timeout: 0.5
    robot_timeout: 0.5
/coplan/sim:
  ros__parameters:
    human: rational-a
    operator: 1
