"""What callbacks and scenes see of a running simulation: a read-only ``State`` with named
fields, and the two small protocols through which a scene adds to a run.

- An ``Observer`` names series variables (``variables``: name -> (units, long_name)) and, called
  with the state, returns their values: the series recorder writes them every sample.
- A ``Check`` is a stability criterion: called with the state it returns ``None`` or a
  ``Breach`` (what, how many fluid particles, the worst one), and the guard stops the run.

Both are pure functions of the state: the simulation calls each once before its clock starts,
so that whatever they compile is compiled outside the timed loop.
"""

from dataclasses import dataclass
from typing import NamedTuple, Optional, Protocol

from .core.fields import KIND, P, PID, RHO, U, V, X, Y


def _read_only(array):
    """A view of ``array`` that cannot be written through."""
    view = array.view()
    view.flags.writeable = False
    return view


class _Field:
    """A named field of ``State``: a read-only view of row ``row`` of the stepper's array
    ``array`` (f, w or ik), taken when it is read (the cell sort swaps the buffers)."""

    def __init__(self, array, row):
        self.array = array
        self.row = row

    def __get__(self, state, owner=None):
        if state is None:
            return self
        return _read_only(getattr(state._st, self.array)[self.row])


class BodyState(NamedTuple):
    """A rigid body at one instant: centre of mass (x, y), heel theta (rad, counter-clockwise),
    velocities (u, v, omega), accelerations (ax, ay, alpha), the fluid force (fx, fy) and its
    moment about the centre of mass, per metre of depth; mass, inertia and gravity. A named
    tuple of plain floats: several callbacks read it every step, and building it costs a fifth
    of a frozen dataclass's time."""

    x: float
    y: float
    theta: float
    u: float
    v: float
    omega: float
    ax: float
    ay: float
    alpha: float
    fx: float
    fy: float
    moment: float
    mass: float
    inertia: float
    g: float

    @property
    def energy(self):
        """Kinetic (translation and rotation) and potential energy, J per metre."""
        return (self.kinetic_energy + 0.5 * self.inertia * self.omega * self.omega
                + self.mass * self.g * self.y)

    @property
    def kinetic_energy(self):
        """Kinetic energy of the translation, J per metre."""
        return 0.5 * self.mass * (self.u * self.u + self.v * self.v)


TOTALS = ("kinetic_energy", "potential_energy", "mass", "rho_min", "rho_max", "x_max", "y_max",
          "internal_energy")


class State:
    """A read-only view of a simulation: the clock (``t``, ``step``, ``dt`` of the last step),
    the particle fields in the solver's cell-sorted order (``x``, ``y``, ``u``, ``v``, ``rho``,
    ``p``, ``kind``, ``pid``: the particle's fixed index), the rigid body (``body``, or None),
    the run's constants and spacing, the fluid totals (computed once per step) and the
    time-step limits of the last evaluation."""

    def __init__(self, stepper, clock, dx):
        self._st = stepper
        self._clock = clock
        self.dx = dx
        self.n = stepper.n
        self.constants = stepper.constants
        self._totals = None
        self._totals_step = None

    # clock
    @property
    def t(self):
        return self._clock.t

    @property
    def step(self):
        return self._clock.step

    @property
    def dt(self):
        return self._clock.dt

    # fields (views of the current buffers: the sort swaps them every evaluation)
    x = _Field("f", X)
    y = _Field("f", Y)
    u = _Field("f", U)
    v = _Field("f", V)
    rho = _Field("f", RHO)
    p = _Field("w", P)
    kind = _Field("ik", KIND)
    pid = _Field("ik", PID)

    @property
    def gravity(self):
        """|g|, m s-2 (0 without gravity)."""
        return -self.constants.gy

    @property
    def limits(self):
        """(largest fluid speed, acceleration, viscous |mu|) of the last evaluation."""
        return self._st.limits

    @property
    def body(self) -> Optional[BodyState]:
        b = self._st.body
        if b is None:
            return None
        return BodyState(*b.state.tolist(), *b.accel.tolist(), *b.force.tolist(), b.mass,
                         b.inertia, b.g)

    @property
    def totals(self):
        """Fluid totals (``TOTALS``: energies, mass, density extremes, x_max, y_max) of the
        current step, computed once per step in a fixed order."""
        if self._totals_step != self.step:
            self._totals = dict(zip(TOTALS, self._st.totals()))
            self._totals_step = self.step
        return self._totals

    def cells(self):
        """(cell_start, grid) of the last cell sort (``core.cells``): the particles of cell c
        are the sorted slots ``cell_start[c] : cell_start[c + 1]``. Since that sort the fluid
        has moved by half a step (the step's second sort is at its half step) and, with
        shifting, by at most 0.1 h more."""
        return _read_only(self._st.cell_start), self._st.grid

    def next_dt(self):
        """The time step the CFL and force limits give next (before any shortening)."""
        return self._st.next_dt()

    def probe(self, px, py, pax, pay):
        """The fluid pressure at wall points (px, py) whose wall moves with acceleration
        (pax, pay) there (``core.probe``: Shepard interpolation from the fluid, NaN where
        none is in the support)."""
        return self._st.probe(px, py, pax, pay)

    def gauges(self, x, y, tx, ty, ax, ay, offsets, owner, count):
        """The readings of gauges (``core.probe.gauge_pressures``): each the mean pressure at
        its sample points ``offsets`` along the wall's tangent (tx, ty) from its point (x, y)
        on a wall accelerating with (ax, ay); a dry point reads 0."""
        return self._st.gauges(x, y, tx, ty, ax, ay, offsets, owner, count)

    def snapshot(self):
        """x, y, u, v, rho, p in the fixed particle order (copies)."""
        return self._st.snapshot()

    def kinds(self):
        """The particle kinds in the fixed particle order (a copy)."""
        return self._st.kind()

    def where(self, i):
        """'particle PID at x = ..., y = ...' for the particle in sorted slot i."""
        f, ik = self._st.f, self._st.ik
        return f"particle {int(ik[PID, i])} at x = {f[X, i]:.4g} m, y = {f[Y, i]:.4g} m"


@dataclass(frozen=True)
class Breach:
    """A failed stability check: what failed, for how many fluid particles, and the sorted slot
    of the worst of them."""

    what: str
    count: int
    worst: int


class Observer(Protocol):
    variables: dict  # name -> (units, long_name) of the series variables it returns

    def __call__(self, state: State) -> dict: ...


class Observe:
    """An observer made of its series ``variables`` and a ``function`` of the state that
    returns their values."""

    def __init__(self, variables, function):
        self.variables = dict(variables)
        self.function = function

    def __call__(self, state):
        return self.function(state)


class Check(Protocol):
    def __call__(self, state: State) -> Optional[Breach]: ...
