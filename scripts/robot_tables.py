"""Parameter tables of the shipped robots, read by ``scripts/build_models.py``.

Each robot is a :class:`RobotSpec`: leg geometry (link lengths in metres),
servo boxes, structural parts and electronics as boxes and cylinders with
their masses [kg], and joint ranges in degrees.  Figures the tables
reproduce (Furuta et al., Table 1; HOAP-1 from the Kurazume paper and the
HOAP-2 proportions): DOF, height, leg length (hip centre to sole) and mass.
Conventions: root link ``waist``; +x forward, +y left, +z up; the zero pose
stands upright with straight legs; yaw joints turn about +z, roll about +x,
pitch and knee about +y; a positive knee angle is flexion.

Edit the tables here and regenerate the robot folders with
``python scripts/build_models.py``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

KGF_CM = 0.0980665  # N m per kgf cm

# --------------------------------------------------------------------------- colours (rgba)
MATERIALS: dict[str, tuple[float, float, float, float]] = {
    "left_leg": (0.16, 0.40, 0.85, 1.0),
    "left_servo": (0.08, 0.20, 0.50, 1.0),
    "right_leg": (0.95, 0.52, 0.12, 1.0),
    "right_servo": (0.62, 0.30, 0.05, 1.0),
    "body": (0.62, 0.63, 0.66, 1.0),
    "body_servo": (0.25, 0.25, 0.28, 1.0),
    "arm": (0.80, 0.81, 0.84, 1.0),
    "electronics": (0.15, 0.48, 0.30, 1.0),
    "battery": (0.12, 0.12, 0.14, 1.0),
    "head": (0.96, 0.84, 0.28, 1.0),
    "camera": (0.05, 0.05, 0.06, 1.0),
}


# --------------------------------------------------------------------------- building blocks
@dataclass(frozen=True)
class Part:
    """A rigid primitive of a link: visual, collision and mass at once.

    ``shape`` is ``box`` (size = x, y, z [m]), ``cylinder`` (size = radius, length; axis
    along the part's z) or ``sphere`` (size = radius,); ``xyz``/``rpy`` place it in the
    link frame [m, rad]; ``kind`` is ``servo``, ``electronics`` or ``structure``.
    """

    name: str
    kind: str
    shape: str
    size: tuple[float, ...]
    xyz: tuple[float, float, float]
    mass: float
    material: str
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass
class Link:
    name: str
    parts: list[Part] = field(default_factory=list)


@dataclass(frozen=True)
class Joint:
    """A URDF joint; ``axis`` is ``x``, ``y``, ``z`` (revolute) or ``None`` (fixed); limits in degrees."""

    name: str
    parent: str
    child: str
    xyz: tuple[float, float, float]
    axis: str | None = None
    lower_deg: float = 0.0
    upper_deg: float = 0.0
    effort: float = 0.0
    velocity: float = 0.0


@dataclass(frozen=True)
class ServoSpec:
    """The actuator used on every joint: ``box`` = (long side, short side, height along the shaft) [m];
    ``stall_current_A`` [A] drawn at stall at the supply ``voltage_V`` [V] (its motor constant,
    ``robots.servos``); ``stiffness_Nm_per_rad`` [N m/rad], when given, is written to every servo
    entry and replaces the type's position stiffness in the simulation (``robots.simulation.servos``)."""

    type: str
    box: tuple[float, float, float]
    mass: float
    stall_torque_Nm: float
    max_speed_rad_s: float
    model: str
    stall_current_A: float
    voltage_V: float
    stiffness_Nm_per_rad: float | None = None


@dataclass(frozen=True)
class LegSpec:
    """Leg geometry [m], masses [kg] and joint ranges (left leg, degrees).

    ``hip_drop``: waist origin above the hip centre (the hip-pitch axis).  ``thigh``:
    hip pitch to knee; ``shank``: knee to ankle pitch; ``ankle_to_sole``: ankle-roll
    axis to the sole.  ``hip_axis_offset``/``ankle_axis_offset`` (5-joint legs): hip
    roll axis above the hip pitch axis, ankle roll axis below the ankle pitch axis.
    """

    tread: float
    hip_drop: float
    thigh: float
    shank: float
    ankle_to_sole: float
    foot: tuple[float, float, float]  # length (x), width (y), plate thickness
    foot_mass: float
    frame_depth: float  # x extent of the thigh and shank side plates
    plate_thickness: float
    thigh_plate_mass: float  # each of two side plates
    shank_plate_mass: float
    bracket_mass: float  # each bracket between crossed servos
    ranges: dict[str, tuple[float, float]]
    hip_yaw: bool = True
    hip_axis_offset: float = 0.0
    ankle_axis_offset: float = 0.0


@dataclass(frozen=True)
class ArmSpec:
    """Arms: ``shoulder`` is the left shoulder-pitch axis point in the torso frame [m];
    ``joints`` from the shoulder out (``shoulder_pitch``, ``shoulder_roll``, optional
    ``shoulder_yaw``, ``elbow``, optional ``gripper``); ranges of the left arm in degrees."""

    shoulder: tuple[float, float, float]
    joints: tuple[str, ...]
    upper_arm: float
    forearm: float
    plate: tuple[float, float]  # x, y cross-section of the arm plates
    upper_mass: float
    fore_mass: float
    hand: tuple[float, float, float]
    hand_mass: float
    ranges: dict[str, tuple[float, float]]


@dataclass(frozen=True)
class HeadSpec:
    """Head: ``neck`` is the head-pan axis point (or the mount) in the torso frame [m];
    ``joints`` is () for a fixed head or (``head_pan``, ``head_tilt``)."""

    neck: tuple[float, float, float]
    joints: tuple[str, ...]
    box: tuple[float, float, float]
    box_z: float  # head box centre above the last head joint (or the mount)
    mass: float
    cameras: int
    camera_mass: float
    ranges: dict[str, tuple[float, float]]


@dataclass(frozen=True)
class RobotSpec:
    """One robot: name, display facts with their sources, and the tables above.

    ``waist_parts`` are in the waist frame; ``torso_joint`` is ``(name, axis, z above the
    waist origin, (lower, upper) deg)`` or None (the torso parts then belong to the
    waist); ``torso_parts`` are in the torso frame (or the waist frame)."""

    name: str
    title: str
    dof: int
    info: dict[str, object]
    servo: ServoSpec
    leg: LegSpec
    waist_parts: tuple[Part, ...]
    sole: tuple[float, float]  # length (x), width (y) [m]
    torso_joint: tuple[str, str, float, tuple[float, float]] | None = None
    torso_parts: tuple[Part, ...] = ()
    arms: ArmSpec | None = None
    head: HeadSpec | None = None
    servo_note: str = ""
    limits: dict[str, float] = field(default_factory=dict)   # robot.toml [limits]: walking limits from the papers
    # robot.toml [defaults.<planner>]: settings that walk in MuJoCo where the paper's setting falls
    # (found by `python scripts/physics_defaults.py`; each entry says what fell and what walks)
    planner_defaults: dict[str, tuple[dict[str, float | str], str]] = field(default_factory=dict)
    # robot.toml [paper.<planner>]: the walking settings a paper gives for this robot (its defaults), with the source
    paper_defaults: dict[str, tuple[dict[str, float | str], str]] = field(default_factory=dict)


def box(name: str, kind: str, size: tuple[float, float, float], xyz: tuple[float, float, float],
        mass: float, material: str) -> Part:
    """A box part (size x, y, z [m]) centred at ``xyz`` [m] in the link frame."""
    return Part(name, kind, "box", tuple(size), tuple(xyz), mass, material)


# --------------------------------------------------------------------------- the robots
# Mk robots: hobby RC servos (Furuta et al. sec. 2.2): +-8.0 kgf cm (Mk.1), +-9.5 kgf cm
# (Mk.2 to Mk.5), 11.6 rad/s (0.09 s/60 deg, stated for Mk.3; used for all).  The paper gives no
# supply or current: 6 V and a stall current of 1.5 A (8.0 kgf cm) or 1.8 A (9.5 kgf cm) are assumed,
# typical of standard-size hobby servos of that torque.
_RC_BOX = (0.040, 0.020, 0.038)
_RC_VOLTAGE = 6.0


def _rc(torque_kgfcm: float, mass: float, stall_current_A: float) -> ServoSpec:
    return ServoSpec("pwm", _RC_BOX, mass, round(torque_kgfcm * KGF_CM, 3), 11.6,
                     f"RC servo, {torque_kgfcm:.1f} kgf cm, 0.09 s/60 deg", stall_current_A, _RC_VOLTAGE)


_MK3_RANGES = {"hip_yaw": (-35, 35), "hip_roll": (-20, 35), "hip_pitch": (-65, 40), "knee": (-1, 125),
               "ankle_pitch": (-45, 45), "ankle_roll": (-20, 20)}
_MK4_RANGES = {"hip_yaw": (-60, 60), "hip_roll": (-30, 50), "hip_pitch": (-100, 60), "knee": (-1, 135),
               "ankle_pitch": (-65, 65), "ankle_roll": (-30, 30)}
_ARM_RANGES = {"shoulder_pitch": (-120, 120), "shoulder_roll": (-10, 100), "shoulder_yaw": (-90, 90),
               "elbow": (-120, 5), "gripper": (-5, 60)}
_HEAD_RANGES = {"head_pan": (-90, 90), "head_tilt": (-30, 45)}
_PAPER = "Furuta et al., Table 1"

# robot.toml [defaults.<planner>]: where a planner's default falls in MuJoCo, the setting that walks, found by
# `python scripts/physics_defaults.py` (it walks 4, 8 and 12 steps from tables at 50 and 100 Hz, and so do the
# settings next to it); each entry says what fell and why
_HOVER = ("vip: at the paper's swing timing the stance hip roll gives way a few degrees, the swing sole, a "
          "millimetre or two above the floor for the last fifth of the step, scuffs and lands early and short")

MK1 = RobotSpec(
    planner_defaults={
        "vip": ({"swing_dwell": 0.09}, f"{_HOVER}: 0.78-0.88 of the distance; hovering 9 % of the single support at "
                "each end walks 0.96-0.98 of it"),
    },
    name="mk1", title="ESYS humanoid Mk.1 (1996): lower body, FRP frame, remote brain", dof=10,
    info={"height_m": 0.325, "leg_length_m": 0.281, "mass_kg": 1.286, "source": _PAPER},
    servo=_rc(8.0, 0.050, 1.5),
    leg=LegSpec(tread=0.090, hip_drop=0.029, thigh=0.1205, shank=0.1205, ankle_to_sole=0.030,
                foot=(0.110, 0.070, 0.006), foot_mass=0.075, frame_depth=0.034, plate_thickness=0.004,
                thigh_plate_mass=0.040, shank_plate_mass=0.038, bracket_mass=0.015,
                ranges={"hip_roll": (-25, 35), "hip_pitch": (-70, 40), "knee": (-1, 120),
                        "ankle_pitch": (-45, 45), "ankle_roll": (-20, 20)},
                hip_yaw=False, hip_axis_offset=0.015, ankle_axis_offset=0.010),
    waist_parts=(
        box("hip_frame", "structure", (0.080, 0.150, 0.006), (0.0, 0.0, 0.012), 0.094, "body"),
        box("receiver_servo_driver", "electronics", (0.030, 0.080, 0.030), (-0.045, 0.0, -0.006), 0.170,
            "electronics"),
    ),
    sole=(0.110, 0.070),
)

MK2 = RobotSpec(
    planner_defaults={
        "final-states": ({"lateral_lean": 9.0, "lateral_rate": 70.0},
                         "Table 2's Mk.3 lateral states (12.5 deg, 109 deg/s) rock Mk.2 over a sole's edge at 4.5 s; "
                         "its own lateral pendulum's (Eq. 25: 9 deg, 78 deg/s at 0.6 s) walk, and 9 deg, 70 deg/s "
                         "is the middle of the settings that walk (0.99 of the distance at worst)"),
        "preview": ({"step_period": 0.55},
                    "at 0.6 s per step the left knee saturates at 4.4 s and Mk.2 falls at 5.0 s (its hip rolls are "
                    "at their torque cap in every walk, and a longer single support gives them longer to sag); "
                    "at 0.55 s it walks 0.95 of the distance at worst"),
        "straight": ({"knee_control": "margin"},
                     "with the stretched support knee Mk.2 covers 0.90 of the distance from a 50 Hz table, its trunk "
                     "tilting 13-25 deg (its hip rolls are at their torque cap); with the knee kept 2 deg from "
                     "straight it walks the whole distance (1.05 of it, 8 steps at 50 and 100 Hz)"),
        "double-support": ({"final_state": "54mm"},
                           "with Table 3's 34 mm row Mk.2 covers 0.86 of the distance from a 50 Hz table; the "
                           "54 mm row walks 0.97 of it (Mk.2 is marginal on its servos: double-support ratios "
                           "0.03 either side fall in longer walks; the paper walked it statically only)"),
    },
    name="mk2", title="ESYS humanoid Mk.2: upper body, large arms, hip yaw, CFRP (static walk)", dof=19,
    info={"height_m": 0.380, "leg_length_m": 0.229, "mass_kg": 2.500, "source": _PAPER},
    servo=_rc(9.5, 0.052, 1.8),
    # tread: the paper gives none; it says Mk.2 "can perform static walk" but not a dynamic one, for "the
    # lack ... of motor torque, especially in the hip" (and Mk.5's hips were narrowed "to reduce the torque
    # requirement in the hip joints").  The support hip roll carries the torso and the swing leg hanging
    # inboard of it, so its torque grows with the tread: with 86 mm every planner's single support needed
    # 1.16-1.30x the 0.93 N m stall torque (measured by inverse dynamics) and every plan fell in simulation,
    # i.e. not even a slow walk -- against the paper.  70 mm brings it to 1.03-1.07x at the peaks (mk1 and
    # mk4 run at 0.96-1.06x), enough to walk, with little to spare.  The soles (60 mm wide) keep a 10 mm gap.
    leg=LegSpec(tread=0.070, hip_drop=0.062, thigh=0.0995, shank=0.0995, ankle_to_sole=0.030,
                foot=(0.090, 0.060, 0.006), foot_mass=0.070, frame_depth=0.032, plate_thickness=0.003,
                thigh_plate_mass=0.030, shank_plate_mass=0.030, bracket_mass=0.012,
                ranges={"hip_yaw": (-40, 40), "hip_roll": (-25, 35), "hip_pitch": (-70, 40), "knee": (-1, 125),
                        "ankle_pitch": (-45, 45), "ankle_roll": (-20, 20)}),
    waist_parts=(
        box("pelvis_plate", "structure", (0.060, 0.120, 0.004), (0.0, 0.0, 0.0), 0.080, "body"),
        Part("waist_pitch_servo", "servo", "box", (0.040, 0.038, 0.020), (0.0, 0.0, 0.012), 0.052, "body_servo"),
    ),
    torso_joint=("waist_pitch", "y", 0.012, (-15, 75)),
    torso_parts=(
        box("torso_frame", "structure", (0.060, 0.100, 0.047), (0.0, 0.0, 0.0335), 0.180, "body"),
        box("battery", "electronics", (0.030, 0.070, 0.030), (-0.044, 0.0, 0.030), 0.240, "battery"),
        box("modem_controller", "electronics", (0.016, 0.070, 0.030), (0.038, 0.0, 0.030), 0.140,
            "electronics"),
        box("modem_head", "structure", (0.045, 0.050, 0.020), (0.0, 0.0, 0.067), 0.050, "head"),
    ),
    arms=ArmSpec(shoulder=(0.0, 0.066, 0.045), joints=("shoulder_pitch", "shoulder_roll", "elbow"),
                 upper_arm=0.085, forearm=0.095, plate=(0.030, 0.026), upper_mass=0.065, fore_mass=0.070,
                 hand=(0.030, 0.022, 0.030), hand_mass=0.050, ranges=_ARM_RANGES),
    sole=(0.090, 0.060),
)

_TABLE3 = "Furuta et al. Table 3 and Fig. 20: Mk.3 walks at 0.6 s per step"
_MK5_WALK = "Furuta et al. Sec. 2: Mk.5 walks with a 0.7 s period and 50 mm steps"
_HOAP1_WALK = ("Kurazume et al. Sec. V: a 4 s walking cycle (2 s per step) and 100 iterations of the convergent "
               "calculation, from the conventional pattern's low waist (Fig. 8: COG 0.243 m, the hip-ankle distance "
               "0.85 of the stretched leg)")

MK3 = RobotSpec(
    paper_defaults={planner: ({"step_period": 0.6}, _TABLE3) for planner in ("vip", "final-states", "double-support")},
    planner_defaults={
        "final-states": ({"final_state": "54mm"},
                         "Table 3's 34 mm row covers 0.80 of the distance from a 50 Hz table (the swing sole travels "
                         "its last 40 mm about a millimetre above the floor and lands short); the 54 mm row, also "
                         "at the paper's 0.6 s, walks 0.98 of it"),
    },
    name="mk3", title="ESYS humanoid Mk.3: lower body, 6-DOF legs with intersecting hip and ankle axes", dof=12,
    info={"height_m": 0.303, "leg_length_m": 0.211, "mass_kg": 1.400, "sole_m": "0.075 x 0.060",
          "source": _PAPER + "; sole 6 x 7.5 cm from sec. 2.2"},
    servo=_rc(9.5, 0.050, 1.8),
    leg=LegSpec(tread=0.080, hip_drop=0.062, thigh=0.0905, shank=0.0905, ankle_to_sole=0.030,
                foot=(0.075, 0.060, 0.006), foot_mass=0.062, frame_depth=0.030, plate_thickness=0.003,
                thigh_plate_mass=0.026, shank_plate_mass=0.026, bracket_mass=0.014, ranges=_MK3_RANGES),
    waist_parts=(
        box("pelvis_plate", "structure", (0.060, 0.110, 0.004), (0.0, 0.0, 0.0), 0.085, "body"),
        box("servo_board_battery", "electronics", (0.065, 0.095, 0.028), (0.0, 0.0, 0.016), 0.299,
            "electronics"),
    ),
    sole=(0.075, 0.060),
)

MK4 = RobotSpec(
    planner_defaults={
        "vip": ({"swing_dwell": 0.1}, f"{_HOVER}: 0.63-0.80 of the distance; hovering walks 0.98 of it"),
        "final-states": ({"step_period": 0.7, "lateral_lean": 14.0, "lateral_rate": 110.0},
                         "at 0.6 s Table 2's Mk.3 lateral states (12.5 deg, 109 deg/s) are a knife edge on Mk.4: "
                         "at 105 or 110 deg/s, or played at the plan's 100 Hz, the lateral rocking grows until it "
                         "tips over a sole's outer edge (4.8-6.4 s); its upper body is heavier on the same servos. "
                         "At 0.7 s with 14 deg, 110 deg/s it walks 1.00 of the distance at worst, and so do the "
                         "settings next to it"),
    },
    name="mk4", title="ESYS humanoid Mk.4: Mk.3 legs with wider ranges, upper body, arms, CCD camera head", dof=23,
    info={"height_m": 0.363, "leg_length_m": 0.209, "mass_kg": 2.000, "source": _PAPER},
    servo=_rc(9.5, 0.046, 1.8),
    leg=LegSpec(tread=0.084, hip_drop=0.062, thigh=0.0895, shank=0.0895, ankle_to_sole=0.030,
                foot=(0.080, 0.060, 0.006), foot_mass=0.050, frame_depth=0.030, plate_thickness=0.003,
                thigh_plate_mass=0.018, shank_plate_mass=0.018, bracket_mass=0.012, ranges=_MK4_RANGES),
    waist_parts=(
        box("pelvis_plate", "structure", (0.060, 0.110, 0.004), (0.0, 0.0, 0.0), 0.070, "body"),
        Part("waist_yaw_servo", "servo", "box", (0.040, 0.020, 0.038), (0.0, 0.0, -0.021), 0.046, "body_servo"),
    ),
    torso_joint=("waist_yaw", "z", 0.002, (-60, 60)),
    torso_parts=(
        box("torso_frame", "structure", (0.055, 0.095, 0.060), (0.0, 0.0, 0.032), 0.121, "body"),
        box("battery", "electronics", (0.022, 0.070, 0.040), (-0.036, 0.0, 0.025), 0.180, "battery"),
        box("modem_board", "electronics", (0.012, 0.070, 0.040), (0.032, 0.0, 0.025), 0.090, "electronics"),
    ),
    arms=ArmSpec(shoulder=(0.0, 0.060, 0.050), joints=("shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow"),
                 upper_arm=0.065, forearm=0.070, plate=(0.026, 0.024), upper_mass=0.020, fore_mass=0.020,
                 hand=(0.024, 0.020, 0.024), hand_mass=0.015, ranges=_ARM_RANGES),
    head=HeadSpec(neck=(0.0, 0.0, 0.062), joints=("head_pan", "head_tilt"), box=(0.045, 0.050, 0.026),
                  box_z=0.004, mass=0.030, cameras=1, camera_mass=0.025, ranges=_HEAD_RANGES),
    sole=(0.080, 0.060),
)

MK5 = RobotSpec(
    # the walk of Sec. 2 is strategy I's; strategies II and III solve their final states for its 50 mm steps,
    # and all four walk it in MuJoCo (0.96-0.99 of the distance)
    planner_defaults={
        "double-support": ({"double_support_ratio": 0.25},
                           "at the paper's 0.7 s and 50 mm the double support the search finds clean (0.16 of the "
                           "step) tips Mk.5 over its right sole's outer edge at 5.7 s from a 50 Hz table; Mk.3's 0.25 "
                           "walks 0.99 of the distance"),
    },
    paper_defaults={
        "vip": ({"step_period": 0.7, "step_length": 0.05}, _MK5_WALK + " (strategy I)"),
        "final-states": ({"step_period": 0.7, "step_length": 0.05, "final_state": "step_length"}, _MK5_WALK),
        "double-support": ({"step_period": 0.7, "step_length": 0.05, "final_state": "step_length"}, _MK5_WALK),
        "multiphase": ({"step_period": 0.7, "step_length": 0.05}, _MK5_WALK),
    },
    # Furuta et al. Sec. 2: Mk.5 "walks with a 0.7 s period and a 50 mm maximum step"
    limits={"step_length_max_m": 0.05},
    name="mk5", title="ESYS humanoid Mk.5 (2000): full body, two arms, stereo camera head, SAGE CPU", dof=24,
    info={"height_m": 0.356, "leg_length_m": 0.202, "mass_kg": 1.900, "source": _PAPER},
    servo=_rc(9.5, 0.045, 1.8),
    leg=LegSpec(tread=0.068, hip_drop=0.062, thigh=0.0865, shank=0.0865, ankle_to_sole=0.029,
                foot=(0.075, 0.055, 0.005), foot_mass=0.040, frame_depth=0.024, plate_thickness=0.0025,
                thigh_plate_mass=0.013, shank_plate_mass=0.013, bracket_mass=0.010, ranges=_MK4_RANGES),
    waist_parts=(
        box("pelvis_plate", "structure", (0.055, 0.100, 0.004), (0.0, 0.0, 0.0), 0.050, "body"),
        box("torso_frame", "structure", (0.050, 0.090, 0.056), (0.0, 0.0, 0.030), 0.080, "body"),
        box("battery", "electronics", (0.022, 0.070, 0.040), (-0.034, 0.0, 0.025), 0.178, "battery"),
        box("sage_cpu_modem", "electronics", (0.012, 0.070, 0.040), (0.031, 0.0, 0.025), 0.090, "electronics"),
    ),
    arms=ArmSpec(shoulder=(0.0, 0.058, 0.048),
                 joints=("shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow", "gripper"),
                 upper_arm=0.060, forearm=0.060, plate=(0.024, 0.022), upper_mass=0.020, fore_mass=0.020,
                 hand=(0.020, 0.006, 0.030), hand_mass=0.008, ranges=_ARM_RANGES),
    head=HeadSpec(neck=(0.0, 0.0, 0.058), joints=("head_pan", "head_tilt"), box=(0.040, 0.060, 0.030),
                  box_z=0.008, mass=0.030, cameras=2, camera_mass=0.018, ranges=_HEAD_RANGES),
    sole=(0.075, 0.055),
)

# HOAP-1 joints are DC motors with reduction gears; the model's actuator boxes carry the
# joint-module masses.  The servo map stands for a rebuild with bus servos.
HOAP1 = RobotSpec(
    paper_defaults={planner: ({"step_period": 2.0, "com_height": 0.243, "iterations": 100}, _HOAP1_WALK)
                    for planner in ("sway", "straight")},
    planner_defaults={
        "final-states": ({"lateral_lean": 9.5, "lateral_rate": 78.0},
                         "Table 2's Mk.3 lateral states (12.5 deg, 109 deg/s) rock HOAP-1 over its left sole's outer "
                         "edge at 5.3 s; its own lateral pendulum's (Eq. 25 at 0.6 s) walk 0.97 of the distance"),
    },
    name="hoap1", title="Fujitsu HOAP-1 (Kurazume et al.): 6-DOF legs, 4-DOF arms", dof=20,
    info={"height_m": 0.48, "leg_length_m": 0.235, "mass_kg": 6.0,
          "source": "Kurazume et al. (HOAP-1: 0.48 m, 6 kg, 20 DOF)",
          "leg_length_source": "HOAP-2 proportions: thigh 0.100 m + shank 0.100 m + ankle to sole 0.035 m "
                               "(no published HOAP-1 leg length)"},
    # Position P Gain 1600 (twice the factory 800): ROBOTIS e-manual, X series control table, address 84
    # (0-16383, K_P = gain/128; the duty, hence the torque below saturation, is linear in it).  k_p at the
    # factory gain is 3.0 N m / (4.1/21.1 rad) = 15.4 N m/rad (robots.simulation.servos, Menagerie OP3
    # identification); doubled: 30.9 N m/rad, full torque at 5.6 deg.  At 15.4 the 6-kg robot sags ~10 deg
    # under load and the open-loop walks fall or fall short (MuJoCo check, see robots/simulation/servos.py).
    servo=ServoSpec("dynamixel-x", (0.046, 0.028, 0.034), 0.135, 3.0, 8.06,
                    "Dynamixel XM430-W210 class (3.0 N m stall, 77 rpm at 12 V)", 2.3, 12.0,
                    stiffness_Nm_per_rad=30.9),
    leg=LegSpec(tread=0.078, hip_drop=0.068, thigh=0.100, shank=0.100, ankle_to_sole=0.035,
                foot=(0.100, 0.060, 0.007), foot_mass=0.140, frame_depth=0.040, plate_thickness=0.004,
                thigh_plate_mass=0.060, shank_plate_mass=0.060, bracket_mass=0.030,
                ranges={"hip_yaw": (-45, 45), "hip_roll": (-25, 45), "hip_pitch": (-82, 71), "knee": (-1, 130),
                        "ankle_pitch": (-61, 61), "ankle_roll": (-25, 25)}),
    waist_parts=(
        box("pelvis_plate", "structure", (0.080, 0.130, 0.006), (0.0, 0.0, 0.0), 0.280, "body"),
        box("torso_shell", "structure", (0.090, 0.130, 0.120), (0.0, 0.0, 0.063), 0.520, "body"),
        box("controller_sensors", "electronics", (0.030, 0.110, 0.100), (-0.050, 0.0, 0.063), 0.700,
            "electronics"),
        box("power_board", "electronics", (0.040, 0.100, 0.090), (0.012, 0.0, 0.063), 0.300, "battery"),
    ),
    arms=ArmSpec(shoulder=(0.0, 0.084, 0.105), joints=("shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow"),
                 upper_arm=0.090, forearm=0.090, plate=(0.036, 0.034), upper_mass=0.060, fore_mass=0.060,
                 hand=(0.030, 0.020, 0.035), hand_mass=0.040, ranges=_ARM_RANGES),
    head=HeadSpec(neck=(0.0, 0.0, 0.123), joints=(), box=(0.070, 0.080, 0.054), box_z=0.027, mass=0.200,
                  cameras=2, camera_mass=0.020, ranges={}),
    sole=(0.100, 0.060),
    servo_note=("HOAP-1 drives its joints with DC motors and reduction gears from a host PC; hobby RC servos "
                "are too weak for its 6-kg body.  The servo map assumes a rebuild with Dynamixel X-class bus "
                "servos (XM430-W210: 3.0 N m stall at 12 V and 2.3 A, 77 rpm = 8.06 rad/s): the single-support knee "
                "torque of a 6-kg robot whose COM is 0.03-0.05 m off the knee axis is 1.8-2.9 N m.  "
                "stiffness_Nm_per_rad: the servos run at Position P Gain 1600, twice the factory 800 "
                "(ROBOTIS e-manual, address 84; torque linear in the gain): 2 x 15.4 = 30.9 N m/rad; "
                "at the factory gain HOAP-1 sags ~10 deg under its 6 kg and its open-loop walks fall "
                "in the MuJoCo check."),
)

ROBOT_SPECS: dict[str, RobotSpec] = {s.name: s for s in (MK1, MK2, MK3, MK4, MK5, HOAP1)}
