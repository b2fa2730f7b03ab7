"""The apertured vibrating screen deck: an analytic wall on a periodic aperture lattice.

The deck is a panel of length L (down the slope), width W and thickness t, inclined at the
deck angle α, perforated by a rectangular lattice of square or slotted apertures a_u × a_v
separated by webs of width w (pitch p = a + w along each axis). It moves as a rigid body with
a linear, circular or elliptical vibration. It is one wall of kind ``WALL_DECK`` for the
engine: ``deck_walls`` is a wall geometry kernel (``dem.geometry``) that handles this kind and
falls back to ``geometry.analytic_walls`` for the planes, so that

    System(..., walls=[deck, *planes], wall_geometry=deck_walls)

runs the deck on the unchanged engine. See ``docs/dem.md``, "The apertured deck".

Geometry (deck frame: u down the slope, v across, n the upward normal; the top surface of
the webs is n = 0, their bottom n = −t). The solid is the union of two families of boxes: the
*long webs*, running along u over the whole panel and repeating along v, and the *cross webs*,
running along v and repeating along u; the outermost webs of each family reach the panel's
edges. The distance from a point to a union is the smallest distance to its parts, and the
nearest box of a family is the one whose web is nearest along the family's repeat axis, found
by folding the coordinate onto the lattice (one ``floor``); so the kernel costs the same for
any number of apertures. A centre inside the solid (overlap beyond the radius) gets the
negative depth to the nearest exterior point: above, below, beyond the panel's edge, or
sideways into the nearest aperture.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numba import njit

from sonoscreen.dem.deck_sides import PIECES, aperture_cell, side_contact
from sonoscreen.dem.geometry import analytic_walls
from sonoscreen.errors import InputError, check_range

#: The apertured deck; params: see ``Deck.params`` (origin, frame, motion, thickness, lattice).
WALL_DECK = 20

#: Offsets of the parameter row (``Deck.params``).
_ORIGIN, _U, _V, _N, _A, _B, _FREQ, _PHASE, _THICK, _AXIS_U, _AXIS_V = (
    0, 3, 6, 9, 12, 15, 18, 19, 20, 21, 28
)  # fmt: skip
#: Per lattice axis: first aperture centre c, pitch p, half aperture h, web w, apertures n,
#: panel bounds lo, hi (n = lo = hi = ±inf along an unbounded axis).
_AXIS_LEN = 7
PARAMS_LEN = _AXIS_V + _AXIS_LEN

#: Largest peak deck speed 2π f max(a, b) accepted [m/s].
MAX_PEAK_SPEED = 10.0


@njit(cache=True)
def deck_offset(params, t):
    """Offset s(t) [m] and velocity ds/dt [m/s] of a deck (parameter row ``params``).

    s(t) = A sin ψ + B cos ψ, ψ = 2π f t + φ, with A = a ê (major semi-axis along the throw
    direction ê) and B = b ê⊥ (minor semi-axis, ê⊥ ⟂ ê in the u–n plane); ds/dt = 2π f
    (A cos ψ − B sin ψ). A deck with f = 0 is at rest with zero offset.
    """
    w = 2.0 * math.pi * params[_FREQ]
    if w == 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    arg = w * t + params[_PHASE]
    s = math.sin(arg)
    c = math.cos(arg)
    a = _A
    b = _B
    return (
        params[a] * s + params[b] * c,
        params[a + 1] * s + params[b + 1] * c,
        params[a + 2] * s + params[b + 2] * c,
        w * (params[a] * c - params[b] * s),
        w * (params[a + 1] * c - params[b + 1] * s),
        w * (params[a + 2] * c - params[b + 2] * s),
    )


@njit(cache=True, inline="always")
def _axis(params, base, x):
    """Along one lattice axis at coordinate x [m]: x minus its nearest point of the nearest
    web, and of the panel."""
    c = params[base]
    p = params[base + 1]
    w = params[base + 3]
    n = params[base + 4]
    lo = params[base + 5]
    hi = params[base + 6]
    finite = n < math.inf
    # web k lies between apertures k − 1 and k, centred at c + (k − ½) p
    k = np.floor((x - c) / p + 1.0)
    if finite:
        k = min(max(k, 0.0), n)
    centre = c + (k - 0.5) * p
    wlo = centre - 0.5 * w
    whi = centre + 0.5 * w
    if finite:
        if k == 0.0:
            wlo = lo
        if k == n:
            whi = hi
    d_web = x - min(max(x, wlo), whi)
    d_panel = x - min(max(x, lo), hi)
    return d_web, d_panel


@njit(cache=True, inline="always")
def _to_hole(params, base, x):
    """Along one lattice axis: the nearest aperture's interval minus x [m]."""
    _, lo, hi = aperture_cell(params, base, x)
    return min(max(x, lo), hi) - x


@njit(cache=True)
def deck_walls(kind, params, t, x, y, z):
    """Wall geometry kernel of the deck (``WALL_DECK``), ``analytic_walls`` for other kinds.

    Returns (distance [m], unit normal from the nearest solid point towards the centre, deck
    velocity [m/s]) for the centre (x, y, z) [m] at time t [s]: one contact per wall, with
    the nearest point of the deck's solid surface (ties: the long webs, whose faces have
    normals ±v, before the cross webs); for a centre inside the solid, minus the depth to the
    nearest exterior point and the normal towards it (ties: the top first).
    """
    if kind < WALL_DECK or kind > WALL_DECK + 4:
        return analytic_walls(kind, params, t, x, y, z)
    ox, oy, oz, vx, vy, vz = deck_offset(params, t)
    rx = x - params[_ORIGIN] - ox
    ry = y - params[_ORIGIN + 1] - oy
    rz = z - params[_ORIGIN + 2] - oz
    pu = rx * params[_U] + ry * params[_U + 1] + rz * params[_U + 2]
    pv = rx * params[_V] + ry * params[_V + 1] + rz * params[_V + 2]
    pn = rx * params[_N] + ry * params[_N + 1] + rz * params[_N + 2]
    thick = params[_THICK]
    if kind != WALL_DECK:  # one of the deck's four sides (``dem.deck_sides``)
        d, cu, cv, cn = side_contact(kind - WALL_DECK, params, _AXIS_U, _AXIS_V, thick, pu, pv,
                                     pn)  # fmt: skip
        nx = cu * params[_U] + cv * params[_V] + cn * params[_N]
        ny = cu * params[_U + 1] + cv * params[_V + 1] + cn * params[_N + 1]
        nz = cu * params[_U + 2] + cv * params[_V + 2] + cn * params[_N + 2]
        return d, nx, ny, nz, vx, vy, vz
    wu, bu = _axis(params, _AXIS_U, pu)
    wv, bv = _axis(params, _AXIS_V, pv)
    dn = pn - min(max(pn, -thick), 0.0)
    long2 = bu * bu + wv * wv + dn * dn  # long webs: clipped to the panel along u
    cross2 = wu * wu + bv * bv + dn * dn  # cross webs: clipped to the panel along v
    if long2 <= cross2:
        d2, du, dv = long2, bu, wv
    else:
        d2, du, dv = cross2, wu, bv
    if d2 > 0.0:
        d = math.sqrt(d2)
        cu = du / d
        cv = dv / d
        cn = dn / d
    else:  # inside the solid: the nearest way out
        d, cu, cv, cn = -pn, 0.0, 0.0, 1.0  # through the top
        if pn + thick < d:
            d, cn = pn + thick, -1.0
        # beyond the panel's edges (infinitely far along an unbounded axis)
        for depth, su, sv in (
            (pu - params[_AXIS_U + 5], -1.0, 0.0),
            (params[_AXIS_U + 6] - pu, 1.0, 0.0),
            (pv - params[_AXIS_V + 5], 0.0, -1.0),
            (params[_AXIS_V + 6] - pv, 0.0, 1.0),
        ):
            if depth < d:
                d, cu, cv, cn = depth, su, sv, 0.0
        hu = _to_hole(params, _AXIS_U, pu)
        hv = _to_hole(params, _AXIS_V, pv)
        hole = math.sqrt(hu * hu + hv * hv)
        if 0.0 < hole < d:
            d, cu, cv, cn = hole, hu / hole, hv / hole, 0.0
        d = -d
    nx = cu * params[_U] + cv * params[_V] + cn * params[_N]
    ny = cu * params[_U + 1] + cv * params[_V + 1] + cn * params[_N + 1]
    nz = cu * params[_U + 2] + cv * params[_V + 2] + cn * params[_N + 2]
    return d, nx, ny, nz, vx, vy, vz


def deck_frame(angle: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit vectors (u down the slope, v across, n the upward normal) of a deck inclined at
    ``angle`` [rad], declining towards +x: u = (cos α, 0, −sin α), v = ŷ, n = (sin α, 0, cos α).
    """
    ca, sa = math.cos(angle), math.sin(angle)
    return np.array([ca, 0.0, -sa]), np.array([0.0, 1.0, 0.0]), np.array([sa, 0.0, ca])


@dataclass(frozen=True)
class Vibration:
    """Rigid vibration of the deck in its u–n plane (the vertical plane along the slope).

    s(t) = a sin ψ ê + b cos ψ ê⊥, ψ = 2π f t + φ, with ê = cos β u + sin β n the throw
    direction at the throw angle β to the deck surface and ê⊥ = −sin β u + cos β n. Linear:
    b = 0; circular: b = a; elliptical: 0 < b <= a (``minor_amplitude``). ``rotation``
    "forward" (b > 0) moves the deck down the slope at the top of its orbit, as a conveying
    circular-motion screen; "backward" reverses it (b < 0). f = 0 is a deck at rest.

    Parameters
    ----------
    shape : "linear", "circular" or "elliptical"
    amplitude : a, semi-axis along ê [m] (half the stroke), in [0, 0.02] m
    frequency : f [Hz], in [0, 1e5] Hz; with a, the peak speed 2π f a <= 10 m/s
    throw_angle : β [rad], in [0, π/2]
    minor_amplitude : b [m] of an elliptical motion, in (0, a]; None otherwise
    rotation : "forward" or "backward" (circular and elliptical)
    phase : φ [rad]
    """

    shape: str = "linear"
    amplitude: float = 0.0
    frequency: float = 0.0
    throw_angle: float = math.pi / 4
    minor_amplitude: float | None = None
    rotation: str = "forward"
    phase: float = 0.0

    def __post_init__(self) -> None:
        shapes = ("linear", "circular", "elliptical")
        if self.shape not in shapes:
            raise InputError("motion.shape", f"{self.shape!r}; allowed: {', '.join(shapes)}")
        if self.rotation not in ("forward", "backward"):
            raise InputError("motion.rotation", f"{self.rotation!r}; allowed: forward, backward")
        a = check_range("motion.amplitude", self.amplitude, 0.0, 0.02, unit="m")
        f = check_range("motion.frequency", self.frequency, 0.0, 1e5, unit="Hz")
        check_range("motion.throw_angle", self.throw_angle, 0.0, math.pi / 2, unit="rad")
        check_range("motion.phase", self.phase, unit="rad")
        if self.shape == "elliptical":
            if self.minor_amplitude is None:
                raise InputError("motion.minor_amplitude", "is required for an elliptical motion")
            check_range("motion.minor_amplitude", self.minor_amplitude, 0.0, a, low_open=True,
                        unit="m")  # fmt: skip
        elif self.minor_amplitude is not None:
            raise InputError(
                "motion.minor_amplitude",
                f"{self.minor_amplitude!r} given for a {self.shape} motion",
            )
        speed = 2 * math.pi * f * a
        if speed > MAX_PEAK_SPEED:
            raise InputError(
                "motion.amplitude",
                f"peak speed 2π f a = {speed:.3g} m/s is outside the allowed range "
                f"[0, {MAX_PEAK_SPEED:g}] m/s",
            )

    @property
    def minor(self) -> float:
        """Signed minor semi-axis b [m] (negative for a backward rotation)."""
        b = {"linear": 0.0, "circular": self.amplitude}.get(self.shape, self.minor_amplitude)
        return -b if self.rotation == "backward" else b

    def axes(self, deck_angle: float) -> tuple[np.ndarray, np.ndarray]:
        """The semi-axis vectors A = a ê and B = b ê⊥ [m] in global coordinates."""
        u, _, n = deck_frame(deck_angle)
        cb, sb = math.cos(self.throw_angle), math.sin(self.throw_angle)
        return self.amplitude * (cb * u + sb * n), self.minor * (-sb * u + cb * n)

    def peak_speed(self) -> float:
        """Peak deck speed 2π f max(a, |b|) [m/s] (A ⟂ B)."""
        return 2 * math.pi * self.frequency * max(self.amplitude, abs(self.minor))


@dataclass(frozen=True)
class Deck:
    """An inclined, apertured, vibrating screen deck (one wall of kind ``WALL_DECK``).

    The panel spans u ∈ [0, L] down the slope and v ∈ [−W/2, W/2] across from ``origin``, the
    middle of its upper (feed) edge on the top surface, and n ∈ [−t, 0]. It holds as many
    apertures as fit with a web of at least w at each edge, n_u = ⌊(L − w)/p_u⌋ by
    n_v = ⌊(W − w)/p_v⌋, centred (the margin widens the outermost webs). An unbounded length
    or width (``math.inf``, for a periodic patch) repeats the lattice without end, with an
    aperture centred at u = 0 (v = 0).

    Parameters
    ----------
    name, material : the wall's name and its material's name in the system
    length, width : L, W [m], in (0, inf]; each must hold one aperture (a + 2w)
    angle : α, inclination to the horizontal [rad], in [0, π/3], declining towards +x
    aperture : a, the aperture's side (square) or the slot's width [m], in (0, 0.1] m
    web : w, web width between apertures [m], in (0, 0.1] m
    thickness : t, web thickness [m], in [0, 0.05] m (0: a zero-thickness sheet)
    shape : "square" or "slot"
    slot_length : length of a slot [m], in [a, 1] m (``shape="slot"`` only)
    slot_orientation : "along" (slots along the flow, u) or "across" (along v)
    origin : (3,) [m]
    motion : the deck's ``Vibration`` (default at rest)
    piece : 0, the whole deck as one contact (its nearest point); 1–4, one of the four sides
        of ``sides`` (``dem.deck_sides``)
    """

    name: str
    material: str
    length: float
    width: float
    angle: float
    aperture: float
    web: float
    thickness: float = 0.0
    shape: str = "square"
    slot_length: float | None = None
    slot_orientation: str = "along"
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)
    motion: Vibration = Vibration()
    piece: int = 0

    @property
    def kind(self) -> int:
        """The wall kind: ``WALL_DECK``, plus the piece of a side (``dem.deck_sides``)."""
        return WALL_DECK + self.piece

    def sides(self) -> list[Deck]:
        """The deck as four walls, one contact each: the webs on each side of a sphere's
        aperture (``dem.deck_sides``), so that a sphere on an aperture's edges touches them all."""
        return [replace(self, name=f"{self.name}.{k}", piece=k) for k in PIECES]

    def __post_init__(self) -> None:
        f = f"deck {self.name}."
        if self.piece not in (0, *PIECES):
            raise InputError(f + "piece", f"{self.piece!r}; allowed: 0 (whole), 1, 2, 3, 4")
        for key in ("length", "width"):
            if getattr(self, key) != math.inf:
                check_range(f + key, getattr(self, key), 0.0, low_open=True, unit="m")
        check_range(f + "angle", self.angle, 0.0, math.pi / 3, unit="rad")
        a = check_range(f + "aperture", self.aperture, 0.0, 0.1, low_open=True, unit="m")
        check_range(f + "web", self.web, 0.0, 0.1, low_open=True, unit="m")
        check_range(f + "thickness", self.thickness, 0.0, 0.05, unit="m")
        if self.shape not in ("square", "slot"):
            raise InputError(f + "shape", f"{self.shape!r}; allowed: square, slot")
        if self.shape == "slot":
            if self.slot_length is None:
                raise InputError(f + "slot_length", "is required for slotted apertures")
            check_range(f + "slot_length", self.slot_length, a, 1.0, unit="m")
            if self.slot_orientation not in ("along", "across"):
                raise InputError(
                    f + "slot_orientation", f"{self.slot_orientation!r}; allowed: along, across"
                )
        elif self.slot_length is not None:
            raise InputError(f + "slot_length", f"{self.slot_length!r} given for square apertures")
        o = np.asarray(self.origin, dtype=float)
        if o.shape != (3,) or not np.all(np.isfinite(o)):
            raise InputError(f + "origin", f"{self.origin!r} is not a finite point")
        if not isinstance(self.motion, Vibration):
            raise InputError(f + "motion", f"{self.motion!r} is not a Vibration")
        for key, span, size in (("length", self.length, self.apertures_uv[0]),
                                ("width", self.width, self.apertures_uv[1])):  # fmt: skip
            need = size + 2 * self.web
            if span < need * (1 - 1e-12):
                raise InputError(
                    f + key,
                    f"{span:g} m holds no aperture; allowed range [{need:g}, inf] m "
                    f"(aperture {size:g} m + a web of {self.web:g} m at each edge)",
                )

    @property
    def apertures_uv(self) -> tuple[float, float]:
        """(a_u, a_v): the aperture's extent down the slope and across [m]."""
        if self.shape == "square":
            return self.aperture, self.aperture
        if self.slot_orientation == "along":
            return self.slot_length, self.aperture
        return self.aperture, self.slot_length

    @property
    def pitch(self) -> tuple[float, float]:
        """(p_u, p_v) = aperture + web along each axis [m]."""
        au, av = self.apertures_uv
        return au + self.web, av + self.web

    @property
    def open_area(self) -> float:
        """Open area of the lattice, a_u a_v / (p_u p_v) [-]."""
        (au, av), (pu, pv) = self.apertures_uv, self.pitch
        return au * av / (pu * pv)

    @property
    def counts(self) -> tuple[float, float]:
        """Apertures along u and across v (``math.inf`` along an unbounded axis)."""
        return tuple(self._axis_row(k)[4] for k in range(2))

    @property
    def panel_open_area(self) -> float:
        """Open area of the whole panel, n_u n_v a_u a_v / (L W) [-] (margins included; the
        lattice's ``open_area`` for an unbounded panel)."""
        if math.inf in (self.length, self.width):
            return self.open_area
        (nu, nv), (au, av) = self.counts, self.apertures_uv
        return nu * nv * au * av / (self.length * self.width)

    def _axis_row(self, k: int) -> list[float]:
        """[c, p, h, w, n, lo, hi] of lattice axis k (0: u, 1: v)."""
        size, pitch = self.apertures_uv[k], self.pitch[k]
        span = (self.length, self.width)[k]
        if span == math.inf:
            return [0.0, pitch, 0.5 * size, self.web, math.inf, -math.inf, math.inf]
        lo = 0.0 if k == 0 else -0.5 * span
        n = float(math.floor((span - self.web) / pitch + 1e-9))
        centre = lo + 0.5 * span - 0.5 * (n - 1) * pitch
        return [centre, pitch, 0.5 * size, self.web, n, lo, lo + span]

    def params(self) -> np.ndarray:
        """The parameter row read by ``deck_walls``: origin (3), u, v, n (3 each), the motion's
        A, B (3 each) [m], f [Hz], φ [rad], t [m], then per axis u, v: c, p, h, w [m], n,
        lo, hi [m]."""
        u, v, n = deck_frame(self.angle)
        a, b = self.motion.axes(self.angle)
        m = self.motion
        return np.concatenate([np.asarray(self.origin, float), u, v, n, a, b,
                              [m.frequency, m.phase, self.thickness],
                              self._axis_row(0), self._axis_row(1)])  # fmt: skip

    def offset(self, t: float) -> np.ndarray:
        """Current displacement of the deck from its rest position [m] (zero for f = 0)."""
        m = self.motion
        if m.frequency == 0.0:
            return np.zeros(3)
        a, b = m.axes(self.angle)
        arg = 2 * math.pi * m.frequency * t + m.phase
        return a * math.sin(arg) + b * math.cos(arg)

    def velocity(self, t: float) -> np.ndarray:
        """Current velocity of the deck [m/s] (the time derivative of ``offset``)."""
        m = self.motion
        if m.frequency == 0.0:
            return np.zeros(3)
        a, b = m.axes(self.angle)
        w = 2 * math.pi * m.frequency
        arg = w * t + m.phase
        return w * (a * math.cos(arg) - b * math.sin(arg))

    def peak_speed(self) -> float:
        """Peak speed of the deck [m/s]."""
        return self.motion.peak_speed()

    @property
    def skippable(self) -> bool:
        """Whether ``dem.wall_near`` may skip it for particles far from it: not a side, whose
        distance jumps at the seams (``dem.deck_sides``)."""
        return self.piece == 0
