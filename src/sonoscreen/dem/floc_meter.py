"""The screen meter of a periodic patch with flocs: the bound fraction of its fines over time.

``FlocMeter`` is a ``dem.screen_reporters.ScreenMeter`` (all of its measurements) that also
samples, every ``bed_interval`` steps from the run's first step on (not only in the steady
window: the break-up starts at once), the spheres finer than ``below`` (the fines) above the
deck's bottom surface:

- *bound*: a fine sphere of the floc material touching another sphere of the floc material
  (a contact with overlap > 0 of the pair that carries the cohesion), as
  ``benchmarks/screen_study_flocs.py``'s ``bound_fraction``; X(t) = bound / fines;
- *intact*: a floc sphere bound at every sample since its first (the survival of the
  first-order break-up, no re-bonding counted). At each sample an intact sphere that is no
  longer bound is a break-up *event*; one that left the system (the undersize or escaped sink
  took it, to be fed again as a free ore sphere) is *censored*; the *exposure* adds the intact
  count of the previous sample times the time between the two [s];
- *passed bound*: at every report (each population event), the floc spheres that went wholly
  through the deck (the ``ScreenMeter``'s passage) while touching another floc sphere: a whole
  floc (or a piece of one) through an aperture;
- *material* of each id (the refeed gives a new id, so it never changes), for the passage rate
  of the free (ore) spheres; and the count per class of the ore spheres over the panel at the
  bed samples (``free_series``, beside ``series``).

The state is saved and restored with the ``ScreenMeter``'s (``meter_<step>.npz``), so that a
resumed run continues it exactly.
"""

from __future__ import annotations

import numpy as np

from sonoscreen.dem.screen_reporters import ScreenMeter
from sonoscreen.errors import check_range


class FlocMeter(ScreenMeter):
    """``ScreenMeter`` with the flocs' samples (module docstring).

    Parameters (besides ``ScreenMeter``'s)
    ----------
    floc_material : index of the floc material in the system's materials
    below : the fines are the spheres of diameter < ``below`` [m] (the ``FlocRule``'s)
    ore_material : index of the free spheres' material (default 0)
    """

    _KEYS = (*ScreenMeter._KEYS, "material", "intact", "floc_step", "floc_fines", "floc_bound",
             "floc_intact", "floc_events", "floc_censored", "floc_exposure", "passed_bound",
             "free_series")  # fmt: skip

    def __init__(self, *args, floc_material: int, below: float, ore_material: int = 0, **kw):
        self.floc_material = int(check_range("floc_material", floc_material, 0))
        self.ore_material = int(check_range("ore_material", ore_material, 0))
        self.below = float(check_range("below", below, 0.0, low_open=True, unit="m"))
        super().__init__(*args, **kw)

    def _reset(self) -> None:
        super()._reset()
        nc = self.n_classes
        self.material = np.full(0, -1, np.int64)  #: per id
        self.intact = np.zeros(0, bool)  #: per id: a floc sphere bound at every sample so far
        self.floc_step = np.zeros(0, np.int64)  #: per floc sample: its step
        self.floc_fines = np.zeros(0, np.int64)  #: fine spheres over the panel
        self.floc_bound = np.zeros(0, np.int64)  #: of them bound
        self.floc_intact = np.zeros(0, np.int64)  #: intact floc spheres in the system
        self.floc_events = np.zeros(0, np.int64)  #: break-ups since the previous sample
        self.floc_censored = np.zeros(0, np.int64)  #: intact ones removed since then
        self.floc_exposure = np.zeros(0)  #: intact sphere-seconds since then [s]
        self.passed_bound = np.zeros(1, np.int64)  #: floc spheres through the deck while bound
        self.free_series = np.zeros((0, nc), np.int64)  #: per bed sample: ore spheres

    def _grow(self, n: int) -> None:
        pad = n - self.material.size
        super()._grow(n)
        if pad > 0:
            self.material = np.concatenate([self.material, np.full(pad, -1, np.int64)])
            self.intact = np.concatenate([self.intact, np.zeros(pad, bool)])

    def report(self, snapshot) -> None:
        ctx = self.context
        ids = np.sort(ctx.ids)
        st = snapshot.state
        self._grow(int(ids.max()) + 1 if ids.size else 0)
        new = self.material[ids] < 0
        self.intact[ids[new & (st.material == self.floc_material)]] = True  # until unbound
        self.material[ids[new]] = st.material[new]
        before = self.pass_step[ids] < 0
        super().report(snapshot)
        bound = self._bound(snapshot)
        through = before & (self.pass_step[ids] >= 0)
        self.passed_bound[0] += int((through & bound).sum())
        step = int(snapshot.step)
        if step % self.bed_interval == 0:
            self._floc_sample(snapshot, ids, bound)
        if step >= self.average_step and step % self.bed_interval == 0:
            _, _, pn = self.deck_coordinates(st.position, snapshot.time)
            on = (pn >= -self.deck.thickness) & (st.material == self.ore_material)
            counts = np.bincount(st.size_class[on], minlength=self.n_classes)[: self.n_classes]
            self.free_series = np.concatenate([self.free_series, counts[None, :]])

    def _bound(self, snapshot) -> np.ndarray:
        """Per row of the snapshot: a floc sphere touching another floc sphere."""
        st, c = snapshot.state, snapshot.contacts
        floc = st.material == self.floc_material
        pair = (c.j >= 0) & floc[c.i] & floc[np.maximum(c.j, 0)]
        bound = np.zeros(st.n, bool)
        bound[c.i[pair]] = True
        bound[c.j[pair]] = True
        return bound

    def _floc_sample(self, snapshot, ids, bound) -> None:
        st = snapshot.state
        _, _, pn = self.deck_coordinates(st.position, snapshot.time)
        fine = (2.0 * st.radius < self.below) & (pn >= -self.deck.thickness)
        present = np.zeros(self.intact.size, bool)
        present[ids] = True
        gone = self.intact & ~present
        broke = np.zeros(self.intact.size, bool)
        broke[ids] = self.intact[ids] & ~bound
        dt = self.context.dt
        span = (int(snapshot.step) - int(self.floc_step[-1])) * dt if self.floc_step.size else 0.0
        exposure = float(self.floc_intact[-1]) * span if self.floc_intact.size else 0.0
        self.intact &= ~(gone | broke)
        self.floc_step = np.append(self.floc_step, int(snapshot.step))
        self.floc_fines = np.append(self.floc_fines, int(fine.sum()))
        self.floc_bound = np.append(self.floc_bound, int((fine & bound).sum()))
        self.floc_intact = np.append(self.floc_intact, int(self.intact.sum()))
        self.floc_events = np.append(self.floc_events, int(broke.sum()))
        self.floc_censored = np.append(self.floc_censored, int(gone.sum()))
        self.floc_exposure = np.append(self.floc_exposure, exposure)
