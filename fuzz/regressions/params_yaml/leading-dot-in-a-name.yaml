# ROS 2 parameters for coplan's nodes, in the standard layout:
#   coplan ros planner --scene examples/scenes/paper-arena.json --ros-config examples/ros/params.yaml
#   coplan ros planner ... --ros-args --params-file examples/ros/params.yaml -p policy:=lookahead
# Every flag of a node is a parameter of the same name in snake_case; `/**` applies to all nodes.
/**:
  ros__parameters:
    frame: map
    he   depth: 1
/coplan/planner:
  ros__parameters:
    policy: proposed
    # mode 2: the intent belief and τ_intent (the names of `coplan sim` and POST /api/sims)
    alpha: 0.3
    beta: 1.0
    gamma: 0.02
    epsilon: 0.05
    evidence: raw
    tau_intent: 0.5
    # mode 1: λ1, λ2 and the exact limit (the names of `coplan plan` and POST /api/missions)
    quedepthst: 10.0
    verify_cost: 1.0
    exact_limit: 16
    .arrive_radius: 0.25
    human_timeout: 0.5
    robot_timeout: 0.5
/cotrue/sim:
  ros__parameters:
    human: rational-a
    operator: 1
