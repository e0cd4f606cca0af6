"""Python builder API: assemble a :class:`~headneck.dynamics.spec.ModelSpec` step by step.

Every method returns the builder (chainable); :meth:`ModelBuilder.build` validates the
whole model (the same checks as a TOML file).  Units are SI and in the keyword names.
"""
from __future__ import annotations

import functools
import threading
from typing import Any, Sequence

import numpy as np

from pydantic import ValidationError

from .spec import (WORLD, BodySpec, CapsuleShape, ContactSpec, EllipsoidShape, TableLaw, ExternalLoadSpec, HertzLaw, HuntCrossleyLaw,
                   JointSpec, KelvinSpec, LankaraniNikravesh, LigamentSpec, LinearLaw, ModelSpec,
                   MuscleSpec, PlaneShape, PrescribedMotion, RotRestraint, SensorSpec, SphereShape,
                   TransRestraint)

__all__ = ["ModelBuilder", "prescribed", "prescribed_from_accelerometer", "ellipsoid", "capsule", "table_law", "CARRIAGE_MASS_KG", "poly_restraint", "trans_restraint", "sphere", "plane", "linear",
           "hertz", "hunt_crossley", "lankarani_nikravesh"]


#: mass of the sliding carriage of the linear impactor test (seed 001), kg
CARRIAGE_MASS_KG = 19.2


_depth = threading.local()


def _plain_errors(fn):
    """Re-raise pydantic's ValidationError as a ValueError in the model-file style: the call
    (with the element's name) and each offending key, without pydantic's URLs."""
    @functools.wraps(fn)
    def wrapper(*args, **kw):
        _depth.n = getattr(_depth, "n", 0) + 1
        try:
            return fn(*args, **kw)
        except ValidationError as exc:
            if _depth.n > 1:
                raise  # reported once, by the call the user made (revolute, not joint)
            from .model_file import _format
            a = args[1:] if args and isinstance(args[0], ModelBuilder) else args
            who = f"{fn.__qualname__}({a[0]!r})" if a and isinstance(a[0], str) else f"{fn.__qualname__}()"
            raise ValueError(_format(exc, who)) from None
        finally:
            _depth.n -= 1
    return wrapper


@_plain_errors
def prescribed(kind: str, time_s, values) -> PrescribedMotion:
    """Prescribed joint motion: ``kind`` "position" | "velocity" | "acceleration"; ``values``
    (N, nv) in the joint's coordinates (rad, m, rad/s, m/s, rad/s^2, m/s^2) at ``time_s`` (N,)."""
    import numpy as np
    v = np.asarray(values, float)
    if v.ndim == 1:
        v = v[:, None]
    return PrescribedMotion(kind=kind, time_s=[float(t) for t in time_s], values=v.tolist())


def prescribed_from_accelerometer(time_s, angular_acceleration_rad_s2, acceleration_m_s2, *,
                                  angular_velocity0_rad_s=(0.0, 0.0, 0.0),
                                  velocity0_m_s=(0.0, 0.0, 0.0)) -> PrescribedMotion:
    """A free / 6dof joint's prescribed motion from 6-DOF sensor data on the child body.

    time_s (n,) s; angular_acceleration_rad_s2 (n, 3) and acceleration_m_s2 (n, 3): the
    child-frame components of the body's angular acceleration and of its origin's
    acceleration, as an accelerometer block on it reads them (gravity removed), e.g. a T1 sled
    pulse; initial angular velocity (rad/s) and velocity (m/s), child frame.  The joint's
    velocity coordinates [w, v] obey dw/dt = alpha and dv/dt = a - w x v (the transport term
    an accelerometer includes); they are integrated here (scipy solve_ivp, DOP853, rtol
    1e-12, inputs interpolated linearly) and returned as a ``velocity`` history.
    """
    from scipy.integrate import solve_ivp

    from .._validate import as_float_array, as_time
    t = as_time(time_s, "time_s")
    al = as_float_array(angular_acceleration_rad_s2, "angular_acceleration_rad_s2", ndim=2)
    ac = as_float_array(acceleration_m_s2, "acceleration_m_s2", ndim=2)
    for nm, a in (("angular_acceleration_rad_s2", al), ("acceleration_m_s2", ac)):
        if a.shape != (t.shape[0], 3):
            raise ValueError(f"{nm} must have shape ({t.shape[0]}, 3) (one row per time_s "
                             f"sample), got {a.shape}")
    w0 = as_float_array(angular_velocity0_rad_s, "angular_velocity0_rad_s", ndim=1)
    v0 = as_float_array(velocity0_m_s, "velocity0_m_s", ndim=1)
    if w0.shape != (3,) or v0.shape != (3,):
        raise ValueError("angular_velocity0_rad_s and velocity0_m_s need 3 components each")

    def rhs(tt, y):
        a_al = np.array([np.interp(tt, t, al[:, k]) for k in range(3)])
        a_ac = np.array([np.interp(tt, t, ac[:, k]) for k in range(3)])
        return np.concatenate([a_al, a_ac - np.cross(y[:3], y[3:])])
    sol = solve_ivp(rhs, (t[0], t[-1]), np.concatenate([w0, v0]), method="DOP853", t_eval=t,
                    rtol=1e-12, atol=1e-14, max_step=float(np.min(np.diff(t))))
    if not sol.success:  # pragma: no cover - smooth linear ODE
        raise ValueError(f"prescribed_from_accelerometer: integration failed: {sol.message}")
    return PrescribedMotion(kind="velocity", time_s=t.tolist(), values=sol.y.T.tolist())


@_plain_errors
def poly_restraint(k1: float = 0.0, k3: float = 0.0, c: float = 0.0) -> RotRestraint:
    """Rotational restraint: moment -(k1*th + k3*th^3) - c*thdot; k1 N*m/rad, k3 N*m/rad^3,
    c N*m*s/rad."""
    return RotRestraint(k1_n_m_per_rad=k1, k3_n_m_per_rad3=k3, c_n_m_s_per_rad=c)


@_plain_errors
def trans_restraint(k1: float = 0.0, k3: float = 0.0, c: float = 0.0) -> TransRestraint:
    """Translational restraint: force -(k1*x + k3*x^3) - c*xdot; N/m, N/m^3, N*s/m."""
    return TransRestraint(k1_n_per_m=k1, k3_n_per_m3=k3, c_n_s_per_m=c)


@_plain_errors
def sphere(radius_m: float, center_m=(0.0, 0.0, 0.0)) -> SphereShape:
    """Sphere shape (body frame), m."""
    return SphereShape(radius_m=radius_m, center_m=tuple(center_m))


@_plain_errors
def plane(point_m=(0.0, 0.0, 0.0), normal=(0.0, 0.0, 1.0), **kw: Any) -> PlaneShape:
    """Plane shape (body frame); ``extent="disc", radius_m=`` or ``extent="rectangle",
    half_size_m=(a, b), in_plane_axis=``."""
    return PlaneShape(point_m=tuple(point_m), normal=tuple(normal), **kw)


@_plain_errors
def ellipsoid(semi_axes_m, center_m=(0.0, 0.0, 0.0), rotation_rad=(0.0, 0.0, 0.0)) -> EllipsoidShape:
    """Ellipsoid shape (body frame): semi-axes (m), centre (m), rotation vector (rad)."""
    return EllipsoidShape(semi_axes_m=tuple(semi_axes_m), center_m=tuple(center_m),
                          rotation_rad=tuple(rotation_rad))


@_plain_errors
def capsule(start_m, end_m, radius_m: float) -> CapsuleShape:
    """Capsule shape (body frame): segment start/end (m) and radius (m)."""
    return CapsuleShape(start_m=tuple(start_m), end_m=tuple(end_m), radius_m=radius_m)


@_plain_errors
def table_law(penetration_m, force_n, *, hysteresis: float = 0.0,
              hysteresis_rate_m_s: float = 1e-3) -> TableLaw:
    """Tabulated force-penetration law with unloading hysteresis (fraction of the load)."""
    return TableLaw(penetration_m=[float(v) for v in penetration_m],
                    force_n=[float(v) for v in force_n], hysteresis=hysteresis,
                    hysteresis_rate_m_s=hysteresis_rate_m_s)


@_plain_errors
def linear(stiffness_n_per_m: float) -> LinearLaw:
    """Linear contact law F = k*d, N/m."""
    return LinearLaw(stiffness_n_per_m=stiffness_n_per_m)


@_plain_errors
def hertz(stiffness: float, exponent: float = 1.5) -> HertzLaw:
    """Hertz law F = k*d^n, k in N/m^n."""
    return HertzLaw(stiffness_n_per_m_n=stiffness, exponent=exponent)


@_plain_errors
def hunt_crossley(stiffness: float, restitution: float, exponent: float = 1.5) -> HuntCrossleyLaw:
    """Hunt–Crossley law from a coefficient of restitution."""
    return HuntCrossleyLaw(stiffness_n_per_m_n=stiffness, restitution=restitution, exponent=exponent)


@_plain_errors
def lankarani_nikravesh(stiffness: float, restitution: float,
                        exponent: float = 1.5) -> LankaraniNikravesh:
    """Lankarani–Nikravesh law from a coefficient of restitution."""
    return LankaraniNikravesh(stiffness_n_per_m_n=stiffness, restitution=restitution,
                              exponent=exponent)


class ModelBuilder:
    """Build a model in code; see the ``headneck.dynamics`` docstring for an example."""

    def __init__(self, name: str = "model", *, gravity_m_s2: Sequence[float] = (0.0, 0.0, 0.0)):
        self.name = name
        self.gravity_m_s2 = tuple(float(g) for g in gravity_m_s2)
        self.bodies: list[BodySpec] = []
        self.joints: list[JointSpec] = []
        self.contacts: list[ContactSpec] = []
        self.kelvins: list[KelvinSpec] = []
        self.ligaments: list[LigamentSpec] = []
        self.muscles: list[MuscleSpec] = []
        self.sensors: list[SensorSpec] = []
        self.group_excitation: dict[str, Any] = {}
        self.loads: list[ExternalLoadSpec] = []

    # -- bodies and joints -----------------------------------------------------------------
    def body(self, name: str, *, mass_kg: float, inertia_kg_m2, cg_m=(0.0, 0.0, 0.0)) -> "ModelBuilder":
        """Add a body (inertia about its CG in body axes: 3 principal values or 3x3)."""
        self.bodies.append(BodySpec(name=name, mass_kg=mass_kg, inertia_kg_m2=inertia_kg_m2,
                                    cg_m=tuple(cg_m)))
        return self

    def joint(self, name: str, type: str, parent: str, child: str, **kw: Any) -> "ModelBuilder":
        """Add a joint of any type (keywords as in :class:`JointSpec`)."""
        for k in ("position_m", "rotation_rad", "axis", "initial_rotation_rad",
                  "initial_position_m", "velocity_m_s", "angular_velocity_rad_s"):
            if k in kw and kw[k] is not None:
                kw[k] = tuple(kw[k])
        self.joints.append(JointSpec(name=name, type=type, parent=parent, child=child, **kw))
        return self

    def revolute(self, name: str, parent: str, child: str, *, axis, position_m=(0.0, 0.0, 0.0),
                 restraint: RotRestraint | None = None, **kw: Any) -> "ModelBuilder":
        """Hinge about ``axis`` (joint frame) at ``position_m`` (parent frame)."""
        return self.joint(name, "revolute", parent, child, axis=axis, position_m=position_m,
                          rotational_restraint=restraint, **kw)

    def free(self, name: str, child: str, *, parent: str = WORLD, position_m=(0.0, 0.0, 0.0),
             velocity_m_s=(0.0, 0.0, 0.0), **kw: Any) -> "ModelBuilder":
        """A loose body (6 DOF, quaternion), starting at ``position_m`` with ``velocity_m_s``
        (both in the parent frame)."""
        return self.joint(name, "free", parent, child, initial_position_m=position_m,
                          velocity_m_s=velocity_m_s, **kw)

    def sixdof(self, name: str, parent: str, child: str, *, position_m=(0.0, 0.0, 0.0),
               rotational_restraint=None, translational_restraint=None, **kw: Any) -> "ModelBuilder":
        """A 6-DOF joint (3 translations + quaternion rotation) with restraints."""
        return self.joint(name, "6dof", parent, child, position_m=position_m,
                          rotational_restraint=rotational_restraint,
                          translational_restraint=translational_restraint, **kw)

    # -- force elements ----------------------------------------------------------------------
    def contact(self, name: str, body_a: str, shape_a, body_b: str, shape_b, law, *,
                friction_mu: float = 0.0, slip_speed_m_s: float = 1e-3) -> "ModelBuilder":
        """Contact between ``shape_a`` on body_a and ``shape_b`` on body_b (either may be the
        world); the pairs are ``spec.CONTACT_PAIRS``, in either order."""
        self.contacts.append(ContactSpec(name=name, body_a=body_a, shape_a=shape_a, body_b=body_b,
                                         shape_b=shape_b, law=law, friction_mu=friction_mu,
                                         slip_speed_m_s=slip_speed_m_s))
        return self

    def kelvin(self, name: str, body_a: str, point_a_m, body_b: str, point_b_m, *,
               stiffness_n_per_m: float, damping_n_s_per_m: float = 0.0,
               rest_length_m: float | None = None) -> "ModelBuilder":
        """Point-to-point spring-damper."""
        self.kelvins.append(KelvinSpec(name=name, body_a=body_a, point_a_m=tuple(point_a_m),
                                       body_b=body_b, point_b_m=tuple(point_b_m),
                                       stiffness_n_per_m=stiffness_n_per_m,
                                       damping_n_s_per_m=damping_n_s_per_m,
                                       rest_length_m=rest_length_m))
        return self

    def ligament(self, name: str, points, *, elongation_m, force_n, slack_length_m=None,
                 damping_n_s_per_m: float = 0.0) -> "ModelBuilder":
        """Tension-only ligament along ``points`` [(body, (x, y, z)), ...]."""
        self.ligaments.append(LigamentSpec(name=name, points=[(b, tuple(r)) for b, r in points],
                                           elongation_m=list(elongation_m), force_n=list(force_n),
                                           slack_length_m=slack_length_m,
                                           damping_n_s_per_m=damping_n_s_per_m))
        return self

    def muscle(self, name: str, points, *, max_force_n: float, **kw: Any) -> "ModelBuilder":
        """Hill muscle along ``points`` (origin, via points..., insertion)."""
        self.muscles.append(MuscleSpec(name=name, points=[(b, tuple(r)) for b, r in points],
                                       max_force_n=max_force_n, **kw))
        return self

    def excite_group(self, group: str, excitation) -> "ModelBuilder":
        """Excitation (constant or [[t_s, u], ...]) of every muscle of ``group``."""
        self.group_excitation[group] = excitation
        return self

    def excite_ratio(self, flexor_groups, extensor_groups, *, excitation,
                     ratio: tuple[float, float] = (20.0, 3.0)) -> "ModelBuilder":
        """Co-contraction at a flexor:extensor ratio (seed 001's "balanced activation").

        Every group in ``flexor_groups`` gets ``excitation`` (a constant, or [[t_s, u], ...]);
        every group in ``extensor_groups`` gets it scaled by ``ratio[1] / ratio[0]``.  Seed 001
        balances its head with 20:3 (extensor activation 0.15 of the flexors', on a level that
        ramps from 0 at t = -80 ms to 0.871 at -60 ms).  Group names may be str or sequences.
        """
        fl = [flexor_groups] if isinstance(flexor_groups, str) else list(flexor_groups)
        ex = [extensor_groups] if isinstance(extensor_groups, str) else list(extensor_groups)
        if not fl or not ex:
            raise ValueError("flexor_groups and extensor_groups must name at least one group each")
        try:
            rf, re_ = (float(ratio[0]), float(ratio[1]))
        except (TypeError, ValueError, IndexError):
            raise TypeError(f"ratio must be a pair of numbers (flexor, extensor), got {ratio!r}") from None
        if not (rf > 0 and re_ >= 0):
            raise ValueError(f"ratio must be (flexor > 0, extensor >= 0), got {ratio!r}")
        scale = re_ / rf
        if isinstance(excitation, (int, float)) and not isinstance(excitation, bool):
            scaled = float(excitation) * scale
        else:
            try:
                scaled = [(float(t), float(u) * scale) for t, u in excitation]
            except (TypeError, ValueError):
                raise TypeError("excitation must be a number or a sequence of (t_s, u) pairs") from None
        for g in fl:
            self.excite_group(g, excitation)
        for g in ex:
            self.excite_group(g, scaled)
        return self

    def load(self, name: str, body: str, *, time_s, force_n=None, moment_n_m=None,
             point_m=(0.0, 0.0, 0.0), frame: str = "world") -> "ModelBuilder":
        """External force (N, at ``point_m`` on ``body``) and moment (N*m) time histories."""
        self.loads.append(ExternalLoadSpec(
            name=name, body=body, point_m=tuple(point_m), frame=frame,
            time_s=[float(t) for t in time_s],
            force_n=None if force_n is None else [tuple(map(float, r)) for r in force_n],
            moment_n_m=None if moment_n_m is None else [tuple(map(float, r)) for r in moment_n_m]))
        return self

    def carriage(self, name: str = "carriage", *, axis=(1.0, 0.0, 0.0), mass_kg: float = CARRIAGE_MASS_KG,
                 position_m=(0.0, 0.0, 0.0), speed_m_s: float = 0.0, prescribed=None,
                 inertia_kg_m2=(1.0, 1.0, 1.0)) -> "ModelBuilder":
        """A sliding carriage (prismatic joint to the world along ``axis``), e.g. the 19.2 kg
        carriage carrying T1 in the linear impactor test (seed 001).  Drive it by a
        ``prescribed`` motion or by a :meth:`load`; weld a T1 to it with a fixed joint."""
        self.body(name, mass_kg=mass_kg, inertia_kg_m2=inertia_kg_m2)
        return self.joint(f"{name}-slide", "prismatic", WORLD, name, axis=axis,
                          position_m=position_m, speed_m_s=speed_m_s, prescribed=prescribed)

    def sensor(self, name: str, body: str, point_m=(0.0, 0.0, 0.0), *, frame: str = "body"
               ) -> "ModelBuilder":
        """A virtual accelerometer at ``point_m`` on ``body``."""
        self.sensors.append(SensorSpec(name=name, body=body, point_m=tuple(point_m), frame=frame))
        return self

    def build(self) -> ModelSpec:
        """Validate and return the ModelSpec."""
        return ModelSpec(name=self.name, gravity_m_s2=self.gravity_m_s2, bodies=self.bodies,
                         joints=self.joints, contacts=self.contacts, kelvins=self.kelvins,
                         ligaments=self.ligaments, muscles=self.muscles,
                         group_excitation=self.group_excitation, loads=self.loads,
                         sensors=self.sensors)


for _n, _f in list(vars(ModelBuilder).items()):
    if callable(_f) and not _n.startswith("_"):
        setattr(ModelBuilder, _n, _plain_errors(_f))
del _n, _f
