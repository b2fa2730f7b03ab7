"""A screen DEM case as data (TOML): an inclined, apertured, vibrating deck fed with spheres.

``ScreenCase`` is the pydantic model of a case file (``examples/screen_dry_coarse.toml``);
quantities carry units (``"4 mm"``, ``"15 deg"``, ``"0.3 kg/s"``), bare numbers are SI
(radians for angles). The frame is the lab's: x horizontal down the flow from the deck's upper
(feed) edge, y across from one side edge (the deck spans 0 <= y <= width), z up, the upper
edge's top surface at z = 0; the deck declines towards +x (``dem.deck``). The model checks
each section on its own; what needs two sections at once (a feed region above the deck, a
particle narrower than the deck, a feed rate the region can take, a stable time step) is
checked by ``scenario.screen.build`` before anything runs, naming the field.
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import Field, model_validator

from sonoscreen.config import ConfigModel, Quantity
from sonoscreen.config.dem import ContactModelConfig, SolidModel
from sonoscreen.config.flocs import FlocSection
from sonoscreen.config.wet import PulpSection, UltrasoundSection
from sonoscreen.dem.deck import MAX_PEAK_SPEED

Length = Quantity("[length]", gt=0, unit="m")
Coordinate = Quantity("[length]", unit="m")
Density = Quantity("[mass]/[length]**3", gt=0, le=3e4, unit="kg/m3")
Time = Quantity("[time]", gt=0, unit="s")

#: Most particles a case may feed (placing and running more takes hours).
MAX_FED = 200_000


class DeckModel(ConfigModel):
    """The panel: length down the slope, width, inclination, apertures and webs.

    Give ``web`` (the web width between apertures) or ``pitch`` (aperture + web), not both.
    """

    length: Quantity("[length]", gt=0, le=10.0, unit="m")
    width: Quantity("[length]", gt=0, le=5.0, unit="m")
    angle: Quantity("[]", ge=0, le=math.pi / 3, unit="rad")
    aperture: Quantity("[length]", gt=0, le=0.1, unit="m")
    web: Quantity("[length]", gt=0, le=0.1, unit="m") | None = None
    pitch: Quantity("[length]", gt=0, le=0.2, unit="m") | None = None
    thickness: Quantity("[length]", ge=0, le=0.05, unit="m") = 0.0
    shape: Literal["square", "slot"] = "square"
    slot_length: Quantity("[length]", gt=0, le=1.0, unit="m") | None = None
    slot_orientation: Literal["along", "across"] = "along"
    #: "nearest": one contact with the deck's nearest point; "sides": four, the webs on each
    #: side of a sphere's aperture (``dem.deck_sides``), as a sphere on an aperture's edges
    contacts: Literal["nearest", "sides"] = "nearest"

    @model_validator(mode="after")
    def _web(self):
        if (self.web is None) == (self.pitch is None):
            raise ValueError("give one of web (between apertures) or pitch (aperture + web)")
        if self.pitch is not None and not self.pitch > self.aperture:
            raise ValueError(
                f"pitch {self.pitch:g} m leaves no web around the aperture {self.aperture:g} m: "
                f"the web (pitch - aperture) would be {self.pitch - self.aperture:g} m; "
                f"allowed pitch range ({self.aperture:g}, 0.2] m"
            )
        if not self.aperture > self.web_width:
            raise ValueError(
                f"aperture {self.aperture:g} m is not larger than the web {self.web_width:g} m "
                f"between apertures; allowed aperture range ({self.web_width:g}, 0.1] m"
            )
        if self.shape == "slot" and self.slot_length is None:
            raise ValueError("slot_length is required for slotted apertures")
        if self.shape == "square" and self.slot_length is not None:
            raise ValueError("slot_length is given for square apertures")
        return self

    @property
    def web_width(self) -> float:
        """The web between apertures [m]."""
        return self.web if self.web is not None else self.pitch - self.aperture


class VibrationModel(ConfigModel):
    """Rigid motion of the deck in its vertical plane along the slope (``dem.deck.Vibration``):
    ``throw_angle`` is to the deck surface (a line 45° to the horizontal on a 15° deck is 60°)."""

    kind: Literal["linear", "circular", "elliptical"] = "linear"
    amplitude: Quantity("[length]", ge=0, le=0.02, unit="m") = 0.0
    frequency: Quantity("[frequency]", ge=0, le=1e5, unit="Hz") = 0.0
    throw_angle: Quantity("[]", ge=0, le=math.pi / 2, unit="rad") = math.pi / 4
    minor_amplitude: Quantity("[length]", gt=0, le=0.02, unit="m") | None = None
    rotation: Literal["forward", "backward"] = "forward"
    phase: Quantity("[]", unit="rad") = 0.0

    @model_validator(mode="after")
    def _speed(self):
        speed = 2 * math.pi * self.frequency * self.amplitude
        if speed > MAX_PEAK_SPEED:
            raise ValueError(
                f"amplitude {self.amplitude:g} m at {self.frequency:g} Hz: peak speed "
                f"2 pi f a = {speed:.3g} m/s is outside the allowed range "
                f"[0, {MAX_PEAK_SPEED:g}] m/s"
            )
        if self.kind == "elliptical" and self.minor_amplitude is None:
            raise ValueError("minor_amplitude is required for an elliptical motion")
        if self.kind != "elliptical" and self.minor_amplitude is not None:
            raise ValueError(f"minor_amplitude is given for a {self.kind} motion")
        if self.minor_amplitude is not None and self.minor_amplitude > self.amplitude:
            raise ValueError(
                f"minor_amplitude {self.minor_amplitude:g} m is outside the allowed range "
                f"(0, amplitude = {self.amplitude:g}] m"
            )
        return self


class WallsModel(ConfigModel):
    """Side walls at the deck's edges (y = 0 and y = width) and a back wall, the vertical
    plane x = ``back_x`` behind the upper edge; all still."""

    sides: bool = True
    back: bool = True
    back_x: Quantity("[length]", le=0, unit="m") = 0.0


class PatchModel(ConfigModel):
    """A periodic patch of the deck (``scenario.patch_build``): ``apertures_along`` ×
    ``apertures_across`` whole aperture pitches, periodic along and across the flow, with the
    real particle sizes, in the deck's own frame (gravity tilted by the deck angle). It is
    filled at the start with ``bed_load`` [kg/m²] of the feed's distribution; each particle
    that passes the deck is fed again, the same sphere, on top of the bed, so the bed stays
    steady. It stands for the deck at ``position`` [m] down the slope from the feed edge of the
    case's ``deck`` (whose length and width place the water flow and the sound; default the
    middle). It measures the passage rate per size class."""

    apertures_along: int = Field(default=4, ge=1, le=1000)
    apertures_across: int = Field(default=4, ge=1, le=1000)
    bed_load: Quantity("[mass]/[length]**2", gt=0, le=1e3, unit="kg/m2")
    position: Quantity("[length]", ge=0, unit="m") | None = None
    fill_fraction: float = Field(default=0.25, gt=0.0, le=0.3)


class SizeClassModel(ConfigModel):
    """Diameters uniform in [lower, upper] (equal: one size); ``fraction`` of the feed (none
    with ``feed.stream``: the size table gives it)."""

    lower: Length
    upper: Length
    fraction: float | None = Field(default=None, gt=0.0)

    @model_validator(mode="after")
    def _ordered(self):
        if not self.upper >= self.lower:
            raise ValueError(f"upper {self.upper:g} m is below lower {self.lower:g} m")
        return self


class DensityModel(ConfigModel):
    """Particle densities: ``uniform`` in [low, high] (equal: one density), or ``discrete``
    ``values`` with probabilities ∝ ``weights``."""

    kind: Literal["uniform", "discrete"] = "uniform"
    low: Density | None = None
    high: Density | None = None
    values: list[Density] | None = None
    weights: list[float] | None = None

    @model_validator(mode="after")
    def _given(self):
        if self.kind == "uniform":
            if self.low is None or self.high is None or self.values or self.weights:
                raise ValueError("a uniform density takes low and high (not values, weights)")
            if not self.high >= self.low:
                raise ValueError(f"high {self.high:g} kg/m3 is below low {self.low:g} kg/m3")
        else:
            if not self.values or self.weights is None or self.low or self.high:
                raise ValueError("a discrete density takes values and weights (not low, high)")
            if len(self.values) != len(self.weights) or min(self.weights) <= 0:
                raise ValueError("weights: give one weight > 0 per value")
        return self


class FeedModel(ConfigModel):
    """What is fed, where and how fast.

    The region is the box [region_lo, region_hi] of centres' space in the lab frame (whole spheres
    inside, above the deck); a periodic patch (``[patch]``) takes neither the region nor an amount
    (it is filled over its whole area with ``patch.bed_load``). Give ``mass_rate`` [kg/s] with a
    total ``mass`` [kg] or ``count`` (fed in batches at that rate until the total is reached; the
    count of a mass is mass / mean particle mass, as LIGGGHTS's ``insert/rate/region``),
    ``mass_rate`` alone (fed until the end), or ``count`` or ``mass`` alone (all at once, as fast as
    the region takes them). ``basis`` says whether the class fractions are by number or by mass.
    """

    region_lo: tuple[Coordinate, Coordinate, Coordinate] | None = None
    region_hi: tuple[Coordinate, Coordinate, Coordinate] | None = None
    classes: list[SizeClassModel] = Field(min_length=1)
    basis: Literal["number", "mass"] = "mass"
    density: DensityModel
    mass: Quantity("[mass]", gt=0, unit="kg") | None = None
    count: int | None = Field(default=None, ge=1, le=MAX_FED)
    mass_rate: Quantity("[mass]/[time]", gt=0, le=1e3, unit="kg/s") | None = None
    velocity: tuple[
        Quantity("[length]/[time]", ge=-100, le=100, unit="m/s"),
        Quantity("[length]/[time]", ge=-100, le=100, unit="m/s"),
        Quantity("[length]/[time]", ge=-100, le=100, unit="m/s"),
    ] = (0.0, 0.0, 0.0)
    attempts: int = Field(default=200, ge=1, le=100_000)
    #: the gangue of the ore's Fe by density (``materials.OreMix``; default quartz, 2.65 g/cm³):
    #: the study's 2.0-4.2 g/cm³ need a lighter one, e.g. its lightest grain's 2.0 g/cm³
    gangue_density: Density | None = None
    #: a size table (CSV or Excel, ``screening.tables.read_size_table``) whose mass between
    #: each class's lower and upper gives the class's fraction (by mass); None: ``fraction``
    stream: str | None = None

    @model_validator(mode="after")
    def _amount(self):
        if self.mass is not None and self.count is not None:
            raise ValueError("give mass or count, not both")
        for k, c in enumerate(self.classes):
            if self.stream is None and c.fraction is None:
                raise ValueError(f"classes[{k}].fraction: required (or give feed.stream)")
            if self.stream is not None and c.fraction is not None:
                raise ValueError(
                    f"classes[{k}].fraction: not used with feed.stream (the size table gives "
                    "each class's mass fraction)"
                )
        if self.stream is not None and self.basis != "mass":
            raise ValueError(f"basis = {self.basis!r}: a size table is by mass; allowed 'mass'")
        if (self.region_lo is None) != (self.region_hi is None):
            raise ValueError("give both region_lo and region_hi")
        if self.region_lo is None:
            return self
        for a in range(3):
            if not self.region_hi[a] > self.region_lo[a]:
                raise ValueError(
                    f"region_hi[{a}] = {self.region_hi[a]:g} m is not above region_lo[{a}] = "
                    f"{self.region_lo[a]:g} m"
                )
        return self


class SinksModel(ConfigModel):
    """Where particles leave: ``undersize_z``, a horizontal plane below the deck (those whose
    centre falls below it passed: the undersize); ``oversize_x``, a vertical plane past the
    discharge end (those beyond it were discharged: the oversize). Default: 5 largest
    diameters below the deck's lowest point, 2 beyond its discharge end. A particle that
    leaves the box around everything (over the side walls, bouncing out) is ``escaped``."""

    undersize_z: Coordinate | None = None
    oversize_x: Coordinate | None = None


class OutputModel(ConfigModel):
    """Times between ParaView frames, ledger rows, checkpoints and progress updates (rounded
    to whole population events)."""

    vtk_every: Time = 0.05
    counts_every: Time = 0.01
    checkpoint_every: Time = 0.25
    progress_every: Time = 0.01


class MeasureModel(ConfigModel):
    """The bed along the deck: sections of ``section_length`` down the slope, height bins of
    ``height_bin`` above the deck (default the largest diameter), averaged over the reports
    from ``average_from`` on; Z and the bed profile every ``bed_every``."""

    section_length: Quantity("[length]", gt=0, unit="m") = 0.01
    height_bin: Quantity("[length]", gt=0, unit="m") | None = None
    average_from: Quantity("[time]", ge=0, unit="s") = 0.0
    bed_every: Time = 0.01


class ScreenCase(ConfigModel):
    """A screen case: the deck, its motion and walls, the feed, the sinks, the materials.

    ``time_step`` defaults to ``time_step_fraction`` × the engine's recommended step
    (``dem.system.recommended_time_step``, the feed's smallest particle); ``event_interval``
    is the steps between population events (feed batches, sinks, measurements); ``skin`` is
    the neighbour-list skin (default half the smallest diameter: fed particles fall fast).
    ``pulp`` and ``ultrasound`` (``config.wet``) make it a wet screen: buoyancy, drag in the
    water draining through the deck, and the ultrasound's effects, as body forces.
    """

    seed: int = Field(default=0, ge=0, lt=2**63)
    duration: Time
    threads: int = Field(default=1, ge=1, le=1024)
    time_step: Quantity("[time]", gt=0, le=1e-2, unit="s") | None = None
    time_step_fraction: float = Field(default=0.2, gt=0.0, le=1.0)
    event_interval: int = Field(default=400, ge=1, le=1_000_000)
    skin: Quantity("[length]", gt=0, le=0.1, unit="m") | None = None
    gravity: Quantity("[length]/[time]**2", ge=0, le=1e3, unit="m/s2") = 9.81
    deck: DeckModel
    vibration: VibrationModel = VibrationModel()
    walls: WallsModel = WallsModel()
    feed: FeedModel
    sinks: SinksModel = SinksModel()
    particle: SolidModel
    wall: SolidModel
    contact: ContactModelConfig
    output: OutputModel = OutputModel()
    measure: MeasureModel = MeasureModel()
    #: the wet pulp around the particles and the ultrasound in it (``config.wet``,
    #: ``dem.wet.body_forces``); none: a dry screen under gravity alone
    pulp: PulpSection | None = None
    ultrasound: UltrasoundSection | None = None
    #: a periodic patch of the deck instead of the whole deck (``PatchModel``)
    patch: PatchModel | None = None
    #: fines fed in flocs bound by cohesive contacts, broken by the cavitation dose
    #: (``config.flocs``, ``scenario.floc_build``); none: single spheres
    flocs: FlocSection | None = None

    @model_validator(mode="after")
    def _domain(self):
        f = self.feed
        if self.patch is None:
            if f.region_lo is None:
                raise ValueError("feed.region_lo: required on a whole deck (the feed region)")
            if f.mass is None and f.count is None and f.mass_rate is None:
                raise ValueError("feed: give mass_rate, mass or count")
            return self
        for key in ("region_lo", "region_hi", "mass", "count", "mass_rate"):
            if getattr(f, key) is not None:
                raise ValueError(
                    f"feed.{key}: not used by a periodic patch (it is filled over its whole "
                    "area with patch.bed_load)"
                )
        for key in ("walls", "sinks"):
            if key in self.model_fields_set:
                raise ValueError(f"{key}: a periodic patch has no walls and no discharge end")
        if self.patch.position is not None and self.patch.position > self.deck.length:
            raise ValueError(
                f"patch.position: {self.patch.position:g} m is outside the allowed range "
                f"[0, deck.length = {self.deck.length:g}] m"
            )
        return self
