"""coplan_mujoco: coplan's scenes as MuJoCo worlds, and a quadrotor that flies coplan's paths.

The planner side stays coplan's Rust binary; this package is the physics side of the loop:

- ``world``: a scene and its truth file as MJCF (floor, objects as geoms named by object id,
  passable objects visible but not colliding);
- ``quadrotor``: the vehicle (mass, inertia, four rotors with thrust limits, yaw torque and
  lag, drag) and its cascaded controller (position -> attitude -> rotor thrusts);
- ``flight``: flying a coplan path in the world and measuring it (targets reached, contacts,
  clearance, tracking error);
- ``report``: the flight report as JSON and as a top-down SVG plot;
- ``sites``: a seeded indoor-site generator and its offscreen RGB-D and segmentation renderer
  (the perception study's sites; see README.md), with the frame writers the survey shares;
- ``survey``: a survey flight with a camera rig writing a TUM RGB-D folder with detections;
- ``mission``: the whole loop (survey, ``coplan map build``, plan with the operator, flight,
  report), offline or over ROS 2 (``operator``: a scripted or terminal operator in rclpy);
- ``rosnode``: the world as the ROS 2 node ``/coplan/sim`` (``episode``: mode 2's replayed
  human and completions; ``tf``: ``/tf`` through Cyclone DDS);
- ``study``: flights over seeded sites, on their true maps or on maps built from a survey.

Run ``python -m coplan_mujoco --help``; docs/mujoco.md describes the numbers.
"""

class InputError(ValueError):
    """Bad input: the message names the file, field or value at fault."""
