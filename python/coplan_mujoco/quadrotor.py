"""The quadrotor: its MJCF model and its cascaded controller (position -> attitude -> thrusts).

The model is our own small indoor drone (numbers in ``PARAMS``, also in docs/mujoco.md): a
1.2 kg body with its inertia, four rotors in an X whose neighbours are 0.25 m apart, each a
MuJoCo actuator on a site that pushes along the body's z axis with 0 to 6 N (thrust-to-weight
2.04) and twists about it with 0.016 N*m per N (the rotor's drag torque, alternating by spin
direction), behind a first-order motor lag of 30 ms. Air drag (linear rotor drag and quadratic
body drag) is applied as an external force each step. The collision shape is the body plate
and the four rotor discs; its farthest point is 0.241 m from the centre, inside the scenes'
0.25 m robot radius.

The controller is the usual cascade: a PD position loop with the reference's velocity and
acceleration fed forward gives a desired acceleration (tilt limited to 35 degrees); that gives
the collective thrust and the desired body z axis (yaw held at 0); a geometric attitude loop on
SO(3) (Lee, Leok and McClamroch 2010) gives the body torques; a mixer turns thrust and torques
into four rotor thrusts within their limits.
"""

import math

import numpy as np

PARAMS = {
    "mass_kg": 1.2,
    "inertia_kg_m2": [0.0060, 0.0060, 0.0116],  # body plate + four motors at 0.177 m
    "rotor_spacing_m": 0.25,  # neighbouring rotors; rotor at (+-0.125, +-0.125)
    "rotor_radius_m": 0.064,
    "rotor_thrust_max_n": 6.0,
    "yaw_torque_per_thrust_m": 0.016,
    "motor_time_constant_s": 0.03,
    "drag_linear_n_s_per_m": 0.3,
    "drag_quadratic_n_s2_per_m2": 0.05,
    "drag_angular_n_m_s": 0.002,
    "body_half_size_m": [0.08, 0.08, 0.025],
    "max_tilt_deg": 35.0,
}

GAINS = {
    "kp_pos": 6.0,  # 1/s^2
    "kd_pos": 4.5,  # 1/s
    "att_natural_freq": 22.0,  # rad/s
    "att_damping": 0.85,
    "max_vertical_acc": 4.0,  # m/s^2
}

G = 9.81
_H = PARAMS["rotor_spacing_m"] / 2
ROTORS = [(_H, _H, -1.0), (-_H, _H, 1.0), (-_H, -_H, -1.0), (_H, -_H, 1.0)]  # x, y, spin sign


def _f(*xs):
    return " ".join(f"{x:.6g}" for x in xs)


# The geom group of the drone's own parts, hidden when its cameras render (`survey.py`) so
# that a survey's frames see the site, never the rotors.
DRONE_GROUP = 3


def camera_xml(name, yaw_deg, pitch_deg, fovy=60.0):
    """A camera on the drone's body, turned `yaw_deg` about body z from the nose (x) and
    pitched `pitch_deg` down, a little under the plate's centre."""
    yaw, pitch = math.radians(yaw_deg), math.radians(pitch_deg)
    fwd = np.array([math.cos(pitch) * math.cos(yaw), math.cos(pitch) * math.sin(yaw),
                    -math.sin(pitch)])
    right = np.array([math.sin(yaw), -math.cos(yaw), 0.0])
    up = np.cross(right, fwd)
    return (f'  <camera name="{name}" pos="0 0 -0.03" xyaxes="{_f(*right, *up)}"'
            f' fovy="{_f(fovy)}"/>')


def body_xml(pos, name="drone", cameras=()):
    """The drone's MJCF body at `pos` (x, y, z), with a free joint; `cameras` are extra
    `camera_xml` lines (a survey's rig)."""
    p = PARAMS
    bx, by, bz = p["body_half_size_m"]
    parts = [
        f'<body name="{name}" pos="{_f(*pos)}">',
        '  <freejoint name="drone_root"/>',
        f'  <inertial pos="0 0 0" mass="{p["mass_kg"]}" diaginertia="{_f(*p["inertia_kg_m2"])}"/>',
        f'  <geom name="drone_body" type="box" size="{_f(bx, by, bz)}" rgba="0.15 0.15 0.18 1"'
        f' mass="0" group="{DRONE_GROUP}"/>',
        '  <site name="drone_imu" pos="0 0 0"/>',
        '  <camera name="drone_cam" pos="0.09 0 0" xyaxes="0 -1 0 0 0 1" fovy="60"/>',
    ]
    for i, (x, y, _) in enumerate(ROTORS):
        parts.append(
            f'  <geom name="drone_arm{i}" type="capsule" fromto="0 0 0 {_f(x, y)} 0"'
            f' size="0.008" rgba="0.2 0.2 0.2 1" mass="0" contype="0" conaffinity="0"'
            f' group="{DRONE_GROUP}"/>')
        parts.append(
            f'  <geom name="drone_rotor{i}" type="cylinder" pos="{_f(x, y, bz + 0.005)}"'
            f' size="{_f(p["rotor_radius_m"], 0.005)}" rgba="0.3 0.5 0.9 0.6" mass="0"'
            f' group="{DRONE_GROUP}"/>')
        parts.append(f'  <site name="rotor{i}" pos="{_f(x, y, bz)}"/>')
    parts.extend(cameras)
    parts.append("</body>")
    return "\n".join("    " + s for s in parts)


def actuators_xml():
    """Four rotor motors: thrust along the site's z, reaction torque about it, motor lag."""
    p = PARAMS
    km, tau, fmax = p["yaw_torque_per_thrust_m"], p["motor_time_constant_s"], p["rotor_thrust_max_n"]
    return "\n".join(
        f'    <general name="rotor{i}" site="rotor{i}" gear="0 0 1 0 0 {_f(s * km)}"'
        f' dyntype="filter" dynprm="{_f(tau)}" ctrllimited="true" ctrlrange="0 {_f(fmax)}"/>'
        for i, (_, _, s) in enumerate(ROTORS))


def sensors_xml():
    return ('    <framepos name="drone_pos" objtype="body" objname="drone"/>\n'
            '    <framelinvel name="drone_vel" objtype="body" objname="drone"/>')


def mixer():
    """The matrix from rotor thrusts to [thrust, tau_x, tau_y, tau_z], and its inverse."""
    km = PARAMS["yaw_torque_per_thrust_m"]
    a = np.array([[1.0] * 4,
                  [y for _, y, _ in ROTORS],
                  [-x for x, _, _ in ROTORS],
                  [s * km for _, _, s in ROTORS]])
    return a, np.linalg.inv(a)


def _vee(m):
    return np.array([m[2, 1], m[0, 2], m[1, 0]])


class Controller:
    """Cascaded position -> attitude -> thrust controller for the model above."""

    def __init__(self):
        self.mass = PARAMS["mass_kg"]
        self.inertia = np.diag(PARAMS["inertia_kg_m2"])
        wn, z = GAINS["att_natural_freq"], GAINS["att_damping"]
        self.k_r = self.inertia @ np.eye(3) * wn ** 2
        self.k_w = self.inertia @ np.eye(3) * 2 * z * wn
        _, self.inv_mix = mixer()
        self.fmax = PARAMS["rotor_thrust_max_n"]
        self.max_h_acc = G * math.tan(math.radians(PARAMS["max_tilt_deg"]))

    def desired_acc(self, p, v, p_ref, v_ref, a_ref):
        a = GAINS["kp_pos"] * (p_ref - p) + GAINS["kd_pos"] * (v_ref - v) + a_ref
        h = math.hypot(a[0], a[1])
        if h > self.max_h_acc:
            a[:2] *= self.max_h_acc / h
        a[2] = min(max(a[2], -GAINS["max_vertical_acc"]), GAINS["max_vertical_acc"])
        return a

    def rotor_thrusts(self, R, omega, acc, yaw=0.0):
        """Rotor thrusts for body rotation R, body rates omega and desired acceleration."""
        f_des = self.mass * (acc + np.array([0.0, 0.0, G]))
        thrust = float(f_des @ R[:, 2])
        b3 = f_des / np.linalg.norm(f_des)
        b1c = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        b2 = np.cross(b3, b1c)
        b2 /= np.linalg.norm(b2)
        rd = np.column_stack([np.cross(b2, b3), b2, b3])
        e_r = 0.5 * _vee(rd.T @ R - R.T @ rd)
        tau = -self.k_r @ e_r - self.k_w @ omega + np.cross(omega, self.inertia @ omega)
        f = self.inv_mix @ np.array([max(thrust, 0.0), *tau])
        return np.clip(f, 0.0, self.fmax)


def drag(v, omega_world):
    """The air's force and torque on the drone (world frame)."""
    p = PARAMS
    speed = float(np.linalg.norm(v))
    force = -(p["drag_linear_n_s_per_m"] + p["drag_quadratic_n_s2_per_m2"] * speed) * v
    return force, -p["drag_angular_n_m_s"] * omega_world
