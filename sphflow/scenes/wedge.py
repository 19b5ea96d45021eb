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
from ..core.body import RigidBody, side_points as points_on_sides
from ..core.fields import BODY
from ..core.guard import inside_wedge
from ..reference import load_reference
from ..config import ConfigError
from ..state import Breach, Observe
from ..theory import GRAVITY
from .base import Particles, wall_behind, wall_count
from .tank import TankScene, free_fall_speed, water

YETTOU = "wedge_yettou2006_25deg_velocity"
ZHAO_FALTINSEN = "wedge_zhao_faltinsen1993_similarity"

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


def both_sides(surface, rows):
    """(p, z) of the surface records ``rows``, each station averaged with its mirror on the
    other side (a symmetric entry: half the noise), from keel to chine."""
    side = np.asarray(surface["side"])
    left, right = np.flatnonzero(side < 0), np.flatnonzero(side > 0)
    p = 0.5 * (surface["p"][rows][:, left] + surface["p"][rows][:, right])
    z = 0.5 * (surface["z"][rows][:, left] + surface["z"][rows][:, right])
    return p, z


class Wedge(TankScene):
    name = "wedge"

    def __init__(self, *, deadrise, breadth, mass, v0, drop_height, tank_width, water_depth,
                 dof, heel, motion, reference, t_end, output_dt, gravity, gauges, surface_dt):
        super().__init__(gravity, gauges)
        self.default_surface_dt = float(surface_dt)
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

    def side_length(self):
        """Keel to chine along a side, m."""
        return 0.5 * self.breadth / math.cos(self.beta)

    def side_points(self, s, side, body):
        """Points at distances ``s`` from the keel along the sides ``side`` (-1 left, +1 right)
        of the wedge in the state ``body`` (a ``state.BodyState``): (x, y, tx, ty, ax, ay),
        with the unit tangent up the side and the wall's acceleration there
        (``core.body.side_points``)."""
        s = np.ascontiguousarray(s, dtype=float)
        side = np.ascontiguousarray(side, dtype=float)
        xk, yk, th = self.wedge_frame(body)
        return tuple(points_on_sides(s, side, math.cos(self.beta), math.sin(self.beta), xk, yk,
                                     th, body.x, body.y, body.ax, body.ay, body.alpha,
                                     body.omega))

    def make_gauges(self, dx):
        from ..gauges import Gauges, wall_locator

        if not self.gauge_specs:
            return None
        on_body = [k for k, g in enumerate(self.gauge_specs) if g.on_body]
        on_walls = [k for k, g in enumerate(self.gauge_specs) if not g.on_body]
        for k in on_body:
            g = self.gauge_specs[k]
            if g.s > self.side_length():
                raise ConfigError(f"scene.gauges[{k}].s", g.s, f"a distance from 0 to "
                                  f"{self.side_length():.4g} m (keel to chine)")
        walls = wall_locator([self.gauge_specs[k] for k in on_walls], self.width,
                             self.spacings(self.width, dx) * dx, self.wall_height)
        s = np.array([self.gauge_specs[k].s for k in on_body])
        side = np.array([1.0 if self.gauge_specs[k].side == "right" else -1.0 for k in on_body])
        n = len(self.gauge_specs)

        if not on_walls:  # the usual case (the default gauges): nothing to merge
            return Gauges(self.gauge_specs, lambda state: self.side_points(s, side, state.body),
                          dx)

        def locate(state):
            out = [np.zeros(n) for _ in range(6)]
            for rows, values in ((on_body, self.side_points(s, side, state.body)),
                                 (on_walls, walls(state))):
                for arr, v in zip(out, values):
                    arr[rows] = v
            return out

        return Gauges(self.gauge_specs, locate, dx)

    def surface_attrs(self):
        """The attributes of ``surface.nc`` beside the run's: the similarity scales."""
        return {"t_contact": self.t_contact, "v0": self.v0, "deadrise": self.deadrise,
                "breadth": self.breadth}

    def surface_stations(self, dx):
        """Stations along both sides at most a spacing apart, keel to chine: (s, side)."""
        n = max(1, math.ceil(self.side_length() / dx))
        s = (np.arange(n) + 0.5) * self.side_length() / n
        return np.concatenate([s, s]), np.concatenate([-np.ones(n), np.ones(n)])

    def theory_band(self, t, g):
        """Downward speed of von Karman and Wagner at times t after first contact (NaN past
        chine wetting)."""
        vk, _ = theory.free_fall(t, self.deadrise, self.mass, self.v0, theory.VON_KARMAN,
                                 g=g, breadth=self.breadth)
        wg, _ = theory.free_fall(t, self.deadrise, self.mass, self.v0, theory.WAGNER, g=g,
                                 breadth=self.breadth)
        return vk, wg

    def similarity_profiles(self, surface, rho0, dx):
        """The records of a constant-speed entry in the similarity window (from when V t spans
        ten particle spacings, after the first-contact acoustic phase, to 80% of Wagner's
        chine-wetting time) in similarity variables, each profile averaged over the two sides (a
        symmetric entry: half the noise): (t after contact, Cp = p / (0.5 rho0 V^2), eta =
        z / (V t)), the last two (record, station) from keel to chine."""
        V = self.v0
        tau = np.asarray(surface["time"]) - self.t_contact
        t_chine = theory.chine_wetting_depth(self.breadth, self.deadrise, theory.WAGNER) / V
        rows = np.flatnonzero((V * tau >= 10.0 * dx) & (tau <= 0.8 * t_chine))
        p, z = both_sides(surface, rows)
        return tau[rows], p / (0.5 * rho0 * V * V), z / (V * tau[rows])[:, None]

    @staticmethod
    def similarity_peak(profiles):
        """The pressure peak of a constant-speed entry in similarity variables, from the
        similarity window's ``profiles`` (``similarity_profiles``): every record's largest Cp
        and the height eta = z / (V t) of its station. Returns (t after contact, Cp_max,
        eta_max) of those records."""
        tau, cp, eta = profiles
        peak = np.argmax(cp, axis=1)
        k = np.arange(tau.size)
        return tau, cp[k, peak], eta[k, peak]

    def pressure_scores(self, profiles, series, rho0):
        """A forced entry's pressure and force in similarity variables over the similarity
        window, from its ``profiles`` (``similarity_profiles``; their peaks,
        ``similarity_peak``): ``cp_max``, ``eta_max`` (medians), the window
        (``similarity_t_start``, ``similarity_t_end``, s after contact), the force coefficient
        F / (rho0 V^3 t) (median; ``force_coefficient``) beside Wagner's pi^3 / (4 tan^2 beta)
        and von Karman's pi / tan^2 beta, and where Zhao & Faltinsen (1993) tabulate this
        deadrise (``shared/reference/wedge_zhao_faltinsen1993_similarity.csv``) their values
        and ``error_cp_max``, ``error_eta_max`` (fractions of them)."""
        tau, cp, eta = self.similarity_peak(profiles)
        if tau.size == 0:
            return {}
        V, tb2 = self.v0, math.tan(self.beta) ** 2
        t = np.asarray(series["t"]) - self.t_contact
        window = (t >= tau[0]) & (t <= tau[-1])
        out = {"cp_max": float(np.median(cp)), "eta_max": float(np.median(eta)),
               "similarity_t_start": float(tau[0]), "similarity_t_end": float(tau[-1]),
               "force_coefficient": float(np.median(np.asarray(series["body_fz"])[window] /
                                                    (rho0 * V ** 3 * t[window]))),
               "force_coefficient_wagner": math.pi ** 3 / (4.0 * tb2),
               "force_coefficient_von_karman": math.pi / tb2}
        ref = load_reference(ZHAO_FALTINSEN)
        row = np.flatnonzero(np.isclose(ref["beta_deg"], self.deadrise))
        if row.size:
            cp_ref, eta_ref = float(ref["Cp_max"][row[0]]), float(ref["eta_max"][row[0]])
            out.update({"cp_max_reference": cp_ref, "eta_max_reference": eta_ref,
                        "error_cp_max": abs(out["cp_max"] / cp_ref - 1.0),
                        "error_eta_max": abs(out["eta_max"] / eta_ref - 1.0)})
        return out

    def score(self, series, state, surface=None):
        """The velocity against momentum theory (free fall) or the force against it and the
        pressure peak against the similarity solution (forced entry), and against the
        experiment where the scene names one."""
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
            if surface is not None:
                profiles = self.similarity_profiles(surface, rho0, state.dx)
                out.update(self.pressure_scores(profiles, series, rho0))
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
    wedge's triangle has leaked through its wall. Only the cells around the wedge are looked
    at (``core.guard.inside_wedge``), widened by what the fluid may have moved since the last
    cell sort: half a step at the largest speed, and a cell for the shifting's 0.1 h."""

    def __init__(self, wedge):
        self.wedge = wedge
        self.tanb = math.tan(wedge.beta)
        self.rows = np.zeros((2, 0), dtype=np.int64)  # scratch: count, first of each cell row

    def __call__(self, state):
        cell_start, grid = state.cells()
        if self.rows.shape[1] < grid.ny:
            self.rows = np.zeros((2, grid.ny), dtype=np.int64)
        xk, yk, th = self.wedge.wedge_frame(state.body)
        pad = 0.5 * state.dt * state.limits[0] + grid.size
        n, first = inside_wedge(state.x, state.y, state.kind, cell_start, grid, xk, yk, th,
                                self.tanb, self.wedge.height, 0.5 * state.dx, pad, self.rows[0],
                                self.rows[1])
        return Breach("fluid inside the wedge", n, first) if n else None
