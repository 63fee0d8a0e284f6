"""Parameter specifications: each parameter is declared once, here or in its planner.

The command line (``--set``), presets and the GUI sliders all read the same
:class:`Param` objects.  Shared quantities (CONTRACT: ``n_steps``,
``step_length`` ...) are declared in this module; a planner takes them with
:func:`shared` (optionally with another default or range) and adds its own.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from gait_designer.planners.common.robot_cache import per_robot_model
from gait_designer.planners.errors import ParamError

if TYPE_CHECKING:
    from gait_designer.robots import Robot


@dataclass(frozen=True)
class Param:
    """One planner parameter.

    A numeric parameter has ``min``/``max``/``step``; a choice has ``choices``.
    ``robot_default``, when given, computes the default from the robot model
    (e.g. the standing COM height), overriding ``default``; ``default`` is then
    the value shown where no robot is known.  ``follows`` names parameters the
    default depends on and ``follow_default`` computes it from the robot and
    their resolved values (``{name: value}``): where the user and the
    robot.toml set none, the default on a robot moves with them (:func:`resolve`).  ``scale`` is ``"length"``,
    ``"time"``, ``"rate"`` (1/time) or ``"accel"`` (1/time²) for a parameter
    whose default and range follow the robot's size (:func:`params_for`),
    ``""`` otherwise.  ``aliases`` are older names of the parameter, accepted wherever a name is
    (:func:`canonical`) and never written.  ``robot_min``, when given, raises the (scaled) range's lower end
    for a robot to the value it computes — the smallest that still makes sense on it (:func:`params_for`).
    """

    name: str
    label: str
    default: float | str
    min: float | None = None
    max: float | None = None
    step: float | None = None
    unit: str = ""
    help: str = ""
    choices: tuple[str, ...] | None = None
    integer: bool = False
    robot_default: Callable[[Robot], float | str] | None = dataclasses.field(default=None, compare=False, repr=False)
    scale: str = ""
    follows: tuple[str, ...] = ()
    follow_default: Callable[[Robot, Mapping[str, Any]], float] | None = dataclasses.field(
        default=None, compare=False, repr=False)
    aliases: tuple[str, ...] = ()
    robot_min: Callable[[Robot], float] | None = dataclasses.field(default=None, compare=False, repr=False)

    @property
    def is_choice(self) -> bool:
        """Whether the parameter is a choice among names rather than a number."""
        return self.choices is not None

    def to_json(self) -> dict[str, Any]:
        """The contract's ``planners --json`` entry."""
        out: dict[str, Any] = {"name": self.name, "label": self.label, "default": self.default}
        if self.aliases:
            out["aliases"] = list(self.aliases)
        if self.is_choice:
            out["choices"] = list(self.choices or ())
        else:
            out.update(min=self.min, max=self.max, step=self.step)
        out.update(unit=self.unit, help=self.help)
        if self.integer:
            out["integer"] = True
        if self.robot_default is not None:
            out["robot_dependent"] = True
        if self.follows:
            out["follows"] = list(self.follows)
        return out

    def default_for(self, robot: Robot | None, *, provisional: bool = False) -> float | str:
        """The default, computed from ``robot`` where the parameter depends on it; with ``provisional``, a
        default found by planning is not waited for (the paper's setting stands in until it is found)."""
        fn = self.robot_default
        if provisional and fn is not None:
            fn = getattr(fn, "provisional", fn)
        if robot is not None and fn is not None and self.is_choice:
            return self.coerce(fn(robot))
        if robot is not None and fn is not None:
            value = float(fn(robot))
            if self.min is not None:
                value = max(value, self.min)
            if self.max is not None:
                value = min(value, self.max)
            return self._snap(value)
        return self.default

    def followed(self, robot: Robot, values: Mapping[str, Any]) -> float:
        """The default that follows ``values`` of the parameters in ``follows`` (``follow_default``), clipped to
        the range and snapped onto the slider grid."""
        if self.follow_default is None:
            raise ValueError(f"{self.name} follows no parameter")
        value = float(self.follow_default(robot, values))
        lo = -math.inf if self.min is None else self.min
        hi = math.inf if self.max is None else self.max
        return self._snap(min(max(value, lo), hi))

    def _snap(self, value: float) -> float:
        """Snap a robot-derived default down onto the slider grid (down: a lower COG stays reachable); the declared
        default stays as it is (a paper's value need not lie on the grid)."""
        if self.step and self.min is not None and value != self.default:
            k = math.floor((value - self.min) / self.step + 1e-9)
            value = self.min + k * self.step
            value = round(value, 12)
        return int(value) if self.integer else float(value)

    def coerce(self, value: Any, *, planner: str = "") -> float | int | str:
        """Validate one value (a number, a numeric string or a choice name)."""
        where = f" for planner '{planner}'" if planner else ""
        if self.is_choice:
            text = str(value)
            if text not in (self.choices or ()):
                raise ParamError(f"{self.name}={value!r} is not a choice{where}; "
                                 f"use one of: {', '.join(self.choices or ())}")
            return text
        if isinstance(value, bool):
            raise ParamError(f"{self.name}={value!r}: expected a number{where}")
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise ParamError(f"{self.name}={value!r}: expected a number{where} (unit: {self.unit or 'none'})") from None
        if not math.isfinite(number):
            raise ParamError(f"{self.name}={value!r}: expected a finite number{where}")
        lo = -math.inf if self.min is None else self.min
        hi = math.inf if self.max is None else self.max
        if not lo - 1e-12 <= number <= hi + 1e-12:
            unit = f" {self.unit}" if self.unit else ""
            raise ParamError(f"{self.name}={number:g} is out of range{where}; pick a value in [{lo:g}, {hi:g}]{unit}")
        if self.integer:
            if abs(number - round(number)) > 1e-9:
                raise ParamError(f"{self.name}={number:g}: expected a whole number{where}")
            return int(round(number))
        return number


def resolve(specs: Sequence[Param], values: Mapping[str, Any] | None = None, *, robot: Robot | None = None,
            planner: str = "", provisional: bool = False) -> dict[str, float | int | str]:
    """Every parameter of ``specs`` with defaults filled in and ``values`` validated.

    A parameter the user does not set takes the robot's ``[defaults.<planner>]``
    value (``Robot.planner_defaults``, from its robot.toml) when it has one,
    else its ``[paper.<planner>]`` value (``Robot.paper_defaults``: a paper's
    setting for this robot), else its ``[defaults]`` value (``Robot.defaults``), else
    :meth:`Param.followed` of the other values where it follows them, else
    :meth:`Param.default_for`.  A ``[defaults]`` value that names a parameter
    this planner does not have is ignored (it is meant for another planner);
    one in ``[defaults.<planner>]`` is an error naming the key.
    ``provisional``: defaults found by planning are not waited for (:meth:`Param.default_for`).
    Raises :class:`ParamError` for an unknown name or a bad value.
    """
    specs = params_for(specs, robot)
    by_name = {p.name: p for p in specs}
    values = canonical(specs, values or {}, planner=planner)
    unknown = sorted(set(values) - set(by_name))
    if unknown:
        where = f" of planner '{planner}'" if planner else ""
        raise ParamError(f"unknown parameter '{unknown[0]}'{where}; known: {', '.join(by_name)}")
    own, own_key = _planner_tables(specs, robot, planner, by_name)
    shared_origin: dict[str, str] = {}
    robot_defaults = canonical(specs, getattr(robot, "defaults", None) or {}, planner=planner, origin=shared_origin)
    out: dict[str, float | int | str] = {}
    for p in specs:
        if p.name in values:
            out[p.name] = p.coerce(values[p.name], planner=planner)
        elif p.name in own:
            out[p.name] = _robot_default(p, robot, own[p.name], planner, key=own_key[p.name])
        elif p.name in robot_defaults:
            out[p.name] = _robot_default(p, robot, robot_defaults[p.name], planner,
                                         key=f"defaults.{shared_origin.get(p.name, p.name)}")
        else:
            out[p.name] = p.default_for(robot, provisional=provisional)
    for p in specs:            # defaults that follow other parameters, from their resolved values
        if robot is not None and p.follow_default is not None and p.name not in values and p.name not in own \
                and p.name not in robot_defaults and all(name in out for name in p.follows):
            try:
                out[p.name] = p.followed(robot, out)
            except (ArithmeticError, ValueError):   # values the follow cannot take: the robot's default stands
                pass
    return out


def _planner_tables(specs: Sequence[Param], robot: Robot | None, planner: str, by_name: Mapping[str, Param]
                    ) -> tuple[dict[str, Any], dict[str, str]]:
    """The robot.toml's ``[paper.<planner>]`` updated by its ``[defaults.<planner>]`` ({name: value}), and the
    robot.toml key each value came from; a name the planner does not have is a :class:`ParamError`."""
    own: dict[str, Any] = {}
    keys: dict[str, str] = {}
    for table, attr in (("paper", "paper_defaults"), ("defaults", "planner_defaults")):
        origin: dict[str, str] = {}
        values = canonical(specs, (getattr(robot, attr, None) or {}).get(planner, {}), planner=planner,
                           origin=origin)
        stray = sorted(set(values) - set(by_name))
        if stray:
            where = getattr(robot, "toml_path", "robot.toml")
            raise ParamError(f"{where}: key '{table}.{planner}.{stray[0]}': planner '{planner}' has no parameter "
                             f"'{stray[0]}'; remove it, or move it to [defaults] if another planner has it "
                             f"(known: {', '.join(by_name)})")
        own.update(values)
        keys.update({name: f"{table}.{planner}.{origin.get(name, name)}" for name in values})
    return own, keys


def canonical(specs: Sequence[Param], values: Mapping[str, Any], *, planner: str = "",
              origin: dict[str, str] | None = None) -> dict[str, Any]:
    """``values`` with every parameter named by its current name: an older name (``Param.aliases``, kept so that
    scripts, presets and robot.toml files written with it still mean what they meant) becomes the parameter's
    name; both names at once is a :class:`ParamError`.  Names of no parameter pass through.  ``origin``, when
    given, receives current name → the name the values used, for messages that quote a file."""
    old = {a: p.name for p in specs for a in p.aliases}
    out: dict[str, Any] = {}
    for key, value in values.items():
        name = old.get(key, key)
        if name in out or (name != key and name in values):
            raise ParamError(f"'{key}' and '{name}' name the same parameter{f' of {planner}' if planner else ''} "
                             f"('{key}' is its older name); give it once, as {name}")
        out[name] = value
        if origin is not None:
            origin[name] = key
    return out


def param_named(specs: Sequence[Param], key: str) -> Param | None:
    """The parameter of ``specs`` named ``key`` (its name or an older one, ``Param.aliases``), or None."""
    return next((p for p in specs if key == p.name or key in p.aliases), None)


def robot_set_defaults(robot: Robot | None, planner: str, specs: Sequence[Param] = ()) -> dict[str, float | str]:
    """The defaults ``robot``'s robot.toml sets for ``planner``: ``[defaults]`` updated by ``[paper.<planner>]``,
    then by ``[defaults.<planner>]`` (older parameter names of ``specs`` read as their current ones,
    :func:`canonical`)."""
    return {**canonical(specs, getattr(robot, "defaults", None) or {}),
            **canonical(specs, (getattr(robot, "paper_defaults", None) or {}).get(planner, {})),
            **canonical(specs, (getattr(robot, "planner_defaults", None) or {}).get(planner, {}))}


def _robot_default(p: Param, robot: Robot | None, value: Any, planner: str, *, key: str) -> float | int | str:
    """A default from the robot.toml's ``[defaults]`` table (``key``), validated like a user's value."""
    try:
        return p.coerce(value, planner=planner)
    except ParamError as exc:
        where = getattr(robot, "toml_path", "robot.toml")
        raise ParamError(f"{where}: key '{key}': {exc}") from None


SIZE_BAND = (0.15, 0.30)   # [m] leg lengths (hip centre to sole) the defaults and ranges are chosen for


def size_factor(robot: Robot | None) -> float:
    """k = L / 0.30 above the band, L / 0.15 below it, 1 inside (L the robot's leg length, ``SIZE_BAND``).

    Length parameters scale by k, periods by √k — the time constant √(h/g)
    of the robot's pendulum scales with the square root of its size — angular
    rates by 1/√k and angular accelerations by 1/k (dynamic similarity: the
    same angles at the same fraction of the step).  Cached per robot model
    (``leg_length`` costs ~2 ms).
    """
    return 1.0 if robot is None else _size_factor(robot)


@per_robot_model
def _size_factor(robot: Robot) -> float:
    from gait_designer.robots.errors import RobotError
    from gait_designer.robots.geometry import leg_length

    try:
        length = float(leg_length(robot))
    except (RobotError, ValueError):
        return 1.0
    lo, hi = SIZE_BAND
    return length / hi if length > hi else length / lo if length < lo else 1.0


def _nice(step: float) -> float:
    """The 1-2-5 number nearest below ``step`` (slider steps stay readable after scaling)."""
    exp = math.floor(math.log10(step))
    mant = step / 10 ** exp
    return round((5 if mant >= 5 else 2 if mant >= 2 else 1) * 10 ** exp, 12)


def size_scale(kind: str, factor: float) -> float:
    """The multiplier of a ``"length"``, ``"time"``, ``"rate"`` or ``"accel"`` quantity for size factor ``factor``."""
    return {"length": factor, "time": math.sqrt(factor), "rate": 1 / math.sqrt(factor), "accel": 1 / factor}[kind]


def scaled(p: Param, factor: float) -> Param:
    """``p`` with its default, range and step scaled for a robot of size factor ``factor`` (:func:`size_factor`)."""
    if factor == 1.0 or not p.scale or p.is_choice:
        return p
    k = size_scale(p.scale, factor)
    step = _nice(p.step * k) if p.step else p.step
    grid = (lambda v: round(round(v / step) * step, 12)) if step else (lambda v: v)
    return dataclasses.replace(p, default=grid(float(p.default) * k),
                               min=None if p.min is None else grid(p.min * k),
                               max=None if p.max is None else grid(p.max * k), step=step)


def params_for(specs: Sequence[Param], robot: Robot | None) -> tuple[Param, ...]:
    """The parameters as they apply to ``robot``: sized ones scaled by :func:`size_factor`, and a range's lower end
    raised to ``Param.robot_min`` where one is given (unchanged when ``robot`` is None)."""
    factor = size_factor(robot)
    return tuple(_raised(scaled(p, factor), robot) for p in specs)


def _raised(p: Param, robot: Robot | None) -> Param:
    if robot is None or p.robot_min is None:
        return p
    low = float(p.robot_min(robot))
    return p if p.min is not None and low <= p.min else dataclasses.replace(p, min=low)


def parse_assignments(items: Sequence[str]) -> dict[str, str]:
    """``["step_length=0.04", ...]`` → ``{"step_length": "0.04"}`` (values still strings)."""
    out: dict[str, str] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ParamError(f"--set {item!r}: expected KEY=VALUE, e.g. --set step_length=0.04")
        out[key.strip()] = value.strip()
    return out


def shared(name: str, **changes: Any) -> Param:
    """A shared parameter, optionally with another default, range or help."""
    return dataclasses.replace(SHARED[name], **changes) if changes else SHARED[name]


def _stand_com_height(robot: Robot) -> float:
    """The robot's standing COG height [m], the default of ``com_height``: its robot.toml's ``[stand]
    com_height``, else derived from the model (``robots.stand.stand_com_height``)."""
    from gait_designer.robots.errors import RobotError
    from gait_designer.robots.stand import stand_com_height

    try:
        return stand_com_height(robot)
    except RobotError as exc:
        raise ParamError(f"{exc}; or pass --set com_height=...") from None


SHARED: dict[str, Param] = {p.name: p for p in (
    Param("n_steps", "Steps", 8, 1, 40, 1, "", "number of steps, start and stop included", integer=True),
    Param("step_length", "Step length", 0.04, 0.0, 0.12, 0.002, "m", "forward distance between successive footprints",
          scale="length"),
    Param("step_period", "Step period", 0.6, 0.2, 4.0, 0.05, "s",
          "duration of one step, single plus double support (half a walking cycle)", scale="time"),
    Param("sway_width", "Sway width", 0.03, 0.0, 0.12, 0.002, "m",
          "peak-to-peak lateral sway of the centre of gravity (Kurazume Sec. II)", scale="length"),
    Param("com_height", "COG height", 0.17, 0.05, 0.6, 0.001, "m",
          "height of the centre of gravity for the pendulum models; default: the robot's [stand] com_height, "
          "else its standing pose's",
          robot_default=_stand_com_height, scale="length"),
    Param("double_support_ratio", "Double support", 0.2, 0.0, 0.6, 0.02, "",
          "fraction of each step spent on both feet"),
    Param("swing_height", "Swing height", 0.02, 0.0, 0.08, 0.002, "m", "peak lift of the swing foot", scale="length"),
    Param("turn", "Turn", 0.0, -20.0, 20.0, 1.0, "deg",
          "heading change per step (coordinate transformation, Kurazume Sec. II-A)"),
    Param("dt", "Time step", 0.01, 0.002, 0.05, 0.001, "s", "sampling interval of the plan"),
)}
