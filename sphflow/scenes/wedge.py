"""A rigid 2D symmetric wedge, apex down, entering calm water in a tank (the seed paper's
section 3.2): free fall (``motion=free``, vertical only or planar) or driven down at constant
speed (``motion=forced``).

Defaults are the Yettou, Desrochers & Champoux (2006) drop test (breadth 1.2 m, 94 kg per metre,
5.05 m/s at first contact, water 2.5 m wide and 1.1 m deep) at the seed paper's deadrise of
20 degrees; Shah's (2010) 20-degree measurements are not public. ``wedge_yettou`` is the same
scene at 25 degrees with the experiment in ``shared/reference/wedge_yettou2006_25deg_velocity.csv``.
y is measured from the tank bottom; the calm surface is at the water depth.
"""

import math

import numpy as np

from .. import theory
from ..core.body import RigidBody
from ..core.fields import BODY
from ..core.guard import inside_wedge
from ..reference import load_reference
from ..state import Breach, Observe
from ..theory import GRAVITY
from .base import Particles, wall_behind, wall_count
from .tank import TankScene, free_fall_speed, water

YETTOU = "wedge_yettou2006_25deg_velocity"

KINEMATICS = {
    "body_z": ("m", "keel elevation above the calm water surface"),
    "body_w": ("m s-1", "vertical velocity of the wedge (positive up)"),
    "body_az": ("m s-2", "vertical acceleration of the wedge"),
    "body_fz": ("N m-1", "vertical hydrodynamic force on the wedge per metre of depth"),
}
PLANAR_KINEMATICS = {
    "body_x": ("m", "horizontal position of the wedge's centre of mass"),
    "body_u": ("m s-1", "horizontal velocity of the wedge"),
    "body_theta": ("rad", "heel angle of the wedge (counter-clockwise)"),
    "body_omega": ("rad s-1", "angular velocity of the wedge"),
    "body_fx": ("N m-1", "horizontal hydrodynamic force per metre of depth"),
    "body_my": ("N", "hydrodynamic moment about the centre of mass per metre"),
}


class Wedge(TankScene):
    name = "wedge"

    def __init__(self, *, deadrise, breadth, mass, v0, drop_height, tank_width, water_depth,
                 dof, heel, motion, reference, t_end, output_dt, gravity):
        super().__init__(gravity)
        self.deadrise = float(deadrise)
        self.beta = math.radians(self.deadrise)
        self.breadth = float(breadth)
        self.mass = float(mass)
        self.v0 = float(v0)
        self.drop_height = float(drop_height)
        self.width = float(tank_width)
        self.depth = float(water_depth)
        self.dof = dof
        self.heel = math.radians(float(heel))
        self.motion = motion
        self.reference = reference
        self.driven = self.motion == "forced"  # a prescribed motion does work on the fluid
        self.default_t_end = float(t_end)
        self.default_output_dt = float(output_dt)
        self.height = 0.5 * self.breadth * math.tan(self.beta)  # chine above keel
        self.wall_height = self.depth + max(0.15 * self.depth, self.drop_height + self.height)
        g = self.g
        if self.motion == "forced" or g == 0.0:
            self.v_release = self.v0
            self.t_contact = self.drop_height / self.v0 if self.v0 > 0 else 0.0
        else:
            self.v_release = math.sqrt(max(self.v0 ** 2 - 2.0 * g * self.drop_height, 0.0))
            self.t_contact = (math.sqrt(self.v_release ** 2 + 2 * g * self.drop_height)
                              - self.v_release) / g

    # -- layout --------------------------------------------------------------------------
    def water(self, dx):
        return [water(0, 0, self.spacings(self.width, dx), self.spacings(self.depth, dx))]

    def keel(self, dx):
        return 0.5 * self.spacings(self.width, dx) * dx, self.surface(dx) + self.drop_height

    def body_offsets(self, dx, layers):
        """Wedge particles relative to the keel at zero heel, and each one's share of its
        layer's length: ``layers`` layers behind the two sides (``base.wall_behind`` of the
        wetted surface chine - keel - chine), so that every layer has a particle on the
        centreline under the keel. The layers run the wall's full thickness behind each side,
        past the deck where the wedge is thinner than the wall: the fluid at a side always
        sees a wall as deep as the kernel's support."""
        return wall_behind(self.surface_outline(), dx, layers)

    def surface_outline(self):
        """The wetted surface at zero heel, relative to the keel: chine, keel, chine."""
        half = 0.5 * self.breadth
        return [(-half, self.height), (0.0, 0.0), (half, self.height)]

    def count(self, dx, layers):
        return super().count(dx, layers) + wall_count(self.surface_outline(), dx, layers)

    def box(self, dx, layers):
        x0, y0, x1, y1 = super().box(dx, layers)
        top = self.keel(dx)[1] + self.height + layers * dx
        return (x0, y0, x1, max(y1, top + 0.25 * (top - y0)))

    def centroid_offset(self):
        """Centre of mass of the solid triangle above the keel (2/3 of the height)."""
        return 2.0 / 3.0 * self.height

    def inertia(self):
        """Moment of inertia about the centre of mass of a uniform triangle of the wedge's
        mass: M (a^2 + b^2 + c^2) / 36 with its three sides."""
        side = 0.5 * self.breadth / math.cos(self.beta)
        return self.mass * (2 * side ** 2 + self.breadth ** 2) / 36.0

    def build(self, dx, layers, rho0, b):
        """The tank, its water and the wedge's particles, and the wedge as a rigid body."""
        tank = self.tank(dx, layers, rho0, b)  # spacing() counts the body too
        lx, ly, share = self.body_offsets(dx, layers)
        xk, yk = self.keel(dx)
        yc = self.centroid_offset()
        c, s = math.cos(self.heel), math.sin(self.heel)
        bx = xk + c * lx - s * (ly - yc)
        by = yk + yc + s * lx + c * (ly - yc)
        n_body = lx.size
        rho = np.full(n_body, rho0)
        zeros = np.zeros(n_body)
        parts = Particles(
            np.concatenate([tank.x, bx]), np.concatenate([tank.y, by]),
            np.concatenate([tank.u, zeros]), np.concatenate([tank.v, zeros - self.v_release]),
            np.concatenate([tank.rho, rho]), np.concatenate([tank.m, rho * dx * share]),
            np.concatenate([tank.kind, np.full(n_body, BODY, dtype=np.int8)]),
            self.box(dx, layers), dx, tank.container,
            {**tank.info, "water_depth": self.surface(dx), "wedge_particles": n_body,
             "deadrise": self.deadrise, "breadth": self.breadth, "body_mass": self.mass,
             "v0": self.v0, "t_contact": self.t_contact})
        dof = "prescribed" if self.motion == "forced" else self.dof
        body = RigidBody(tank.n, lx, ly - yc, self.mass, self.inertia(), xk, yk + yc, 0.0,
                         -self.v_release, dof, self.g, theta=self.heel)
        return parts, body

    def v_ref(self):
        """Reference speed for c0: twice the impact speed, because the flow near the spray
        roots runs several times faster than the wedge (with the default c0_factor of 10,
        c0 = 20 v0; c0 = 10 v0 gave 4.2% RMS against Yettou et al. at 51,800 particles and
        c0 = 20 v0 3.3%), or the free-fall speed over the water depth if larger."""
        return max(2.0 * self.v0, free_fall_speed(self.depth, GRAVITY))

    def wedge_frame(self, body):
        """Keel position and heel of the wedge for a ``state.BodyState``."""
        yc = self.centroid_offset()
        return body.x + math.sin(body.theta) * yc, body.y - math.cos(body.theta) * yc, body.theta

    # -- what the wedge adds to a run ----------------------------------------------------
    def observers(self):
        variables = dict(KINEMATICS)
        if self.dof == "planar":
            variables.update(PLANAR_KINEMATICS)
        return [Observe(variables, self._kinematics)]

    def _kinematics(self, state):
        body = state.body
        keel = self.wedge_frame(body)[1]
        out = {"body_z": keel - self.surface(state.dx), "body_w": body.v, "body_az": body.ay,
               "body_fz": body.fy}
        if self.dof == "planar":
            out.update({"body_x": body.x, "body_u": body.u, "body_theta": body.theta,
                        "body_omega": body.omega, "body_fx": body.fx, "body_my": body.moment})
        return out

    def checks(self):
        return [InsideWedge(self)]

    def theory_band(self, t, g):
        """Downward speed of von Karman and Wagner at times t after first contact (NaN past
        chine wetting)."""
        vk, _ = theory.free_fall(t, self.deadrise, self.mass, self.v0, theory.VON_KARMAN,
                                 g=g, breadth=self.breadth)
        wg, _ = theory.free_fall(t, self.deadrise, self.mass, self.v0, theory.WAGNER, g=g,
                                 breadth=self.breadth)
        return vk, wg

    def score(self, series, state):
        """The velocity against momentum theory (free fall) or the force against it (forced
        entry), and against the experiment where the scene names one."""
        rho0, g = state.constants.rho0, state.gravity
        t = np.asarray(series["t"]) - self.t_contact
        down = -np.asarray(series["body_w"])
        fz = np.asarray(series["body_fz"])
        after = t >= 0.0
        out = {}
        if not after.any() or self.v0 <= 0:
            return out
        ta, va, fa = t[after], down[after], fz[after]
        if self.motion == "forced":
            early = ta <= 0.5 * theory.chine_wetting_depth(self.breadth, self.deadrise,
                                                            theory.WAGNER) / self.v0
            fk = theory.forced_force(ta, self.deadrise, self.v0, theory.VON_KARMAN, rho0)
            fw = theory.forced_force(ta, self.deadrise, self.v0, theory.WAGNER, rho0)
            if early.sum() > 2:
                scale = fw[early].max()
                d = theory.band_distance(fa[early], fk[early], fw[early]) / scale
                out["error_force_theory"] = float(np.sqrt(np.mean(d * d)))
            return out
        vk, wg = self.theory_band(ta, g)
        valid = np.isfinite(vk) & np.isfinite(wg)
        if valid.any():
            d = theory.band_distance(va[valid], vk[valid], wg[valid]) / self.v0
            out["error_velocity_theory"] = float(np.sqrt(np.mean(d * d)))
            out["theory_valid_until_s"] = float(ta[valid].max())
        if self.reference == "yettou2006":
            ref = load_reference(YETTOU)
            tr = ref["t_ms"] * 1e-3
            sel = tr <= ta.max()
            if sel.any():
                rel = (np.interp(tr[sel], ta, va) - ref["v_down_m_per_s"][sel]) / self.v0
                out["error_velocity_rms"] = float(np.sqrt(np.mean(rel * rel)))
                out["error_velocity_max"] = float(np.max(np.abs(rel)))
        return out


class InsideWedge:
    """The wedge's stability check: fluid deeper than half a particle spacing inside the
    wedge's triangle has leaked through its wall."""

    def __init__(self, wedge):
        self.wedge = wedge
        self.tanb = math.tan(wedge.beta)
        self.flags = np.zeros(0, dtype=np.int8)

    def __call__(self, state):
        if self.flags.size != state.n:
            self.flags = np.zeros(state.n, dtype=np.int8)
        xk, yk, th = self.wedge.wedge_frame(state.body)
        n = inside_wedge(state.x, state.y, state.kind, xk, yk, th, self.tanb, self.wedge.height,
                         0.5 * state.dx, self.flags)
        return Breach("fluid inside the wedge", n, int(np.argmax(self.flags))) if n else None
