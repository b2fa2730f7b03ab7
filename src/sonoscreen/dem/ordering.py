"""The order of the particles in memory: three orders of the neighbour-list cells (Morton,
slabs, slabs cut into bands), the permutation that sorts the particles by the best one, and how
local a half list is.

The force pass reads, for each particle i, the data of its partners j (positions, velocities,
spins, radii, masses, force rows). When the partners of i lie far from i in the arrays, each
is a cache miss; in a bed that flows, a particle's neighbours change, and an order that was
local decays. Sorting the particles by a key of their cell puts particles that are close in
space close in memory (as MD codes do: LAMMPS ``atom_modify sort`` by bin; Anderson, Lorenz &
Travesset, *J. Comput. Phys.* 227, 5342 (2008) with a Hilbert curve). Two keys:

- the Morton key (the cell coordinates' bits interleaved, Morton 1966): local at every scale,
  but a pair that straddles the boundary of a large block of the curve lies far apart (on a
  shallow bed of 9·10⁴ spheres ~11 % of the pairs are over ``WINDOW`` apart);
- slabs: the cells in lexicographic order, the axis with the most occupied cells slowest and
  the one with the fewest fastest; a partner lies at most about one slab away (the particles
  of one cell layer across the slowest axis), so where a slab holds fewer than ``WINDOW``
  particles almost every pair is near (1.3 % on that bed), and beyond it a third of the pairs
  are far;
- bands: the slabs of a band of B cells along the middle axis, band after band, B the largest
  whose slab holds at most ``rows`` particles (``WINDOW``/2 and ``WINDOW``/4 are tried): a
  partner lies within about two such slabs, only the pairs across a band's edge (~1/B of
  those with a step along that axis) are far. On the settled bed of 10⁵ spheres (48 × 48 × 19
  occupied cells) the bands of 23 cells leave 3.3 % of the pairs far, Morton 11.3 %, slabs
  34 % (over 8192 rows: 3.2 %, 5.8 %, 0.8 %).

``best_order`` takes the one with the fewest far pairs, measured on the present list's pairs
(ties: the first of Morton, slabs, bands).

``far_fraction`` measures the locality of a half list: the fraction of its pairs whose partner
j lies more than ``WINDOW`` rows after i. ``WINDOW`` = 2048 rows of the ~150 bytes of partner
data a pair reads (positions, velocities, spins, radius, mass, inertia, material, a force and
a torque row) is ~300 kB, about the L2 cache of one core (512 kB on the development machine):
partners within it are mostly cache hits.
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: Rows after i within which a partner counts as near (see the module docstring).
WINDOW = 2048
#: A list is sorted again when more than this fraction of its pairs are far ...
FAR_MIN = 0.05
#: ... and more than this multiple of the fraction measured right after the last sort.
FAR_GROWTH = 2.0


@njit(cache=True)
def _spread(v):
    """The 21 low bits of ``v`` moved to every third bit (bit b to bit 3 b)."""
    v &= 0x1FFFFF
    v = (v | (v << 32)) & 0x1F00000000FFFF
    v = (v | (v << 16)) & 0x1F0000FF0000FF
    v = (v | (v << 8)) & 0x100F00F00F00F00F
    v = (v | (v << 4)) & 0x10C30C30C30C30C3
    v = (v | (v << 2)) & 0x1249249249249249
    return v


@njit(cache=True)
def morton_keys(pos, lo, length, ncell):
    """Morton key of the cell of each particle (``ncell`` cells per axis over ``length`` from
    ``lo``, positions clamped into the grid); (N,) int64."""
    n = pos.shape[0]
    keys = np.empty(n, np.int64)
    for i in range(n):
        key = 0
        for a in range(3):
            k = int(np.floor((pos[i, a] - lo[a]) / length[a] * ncell[a]))
            k = min(max(k, 0), ncell[a] - 1)
            key |= _spread(k) << a
        keys[i] = key
    return keys


def _cells(pos, lo, length, ncell) -> np.ndarray:
    c = np.floor((pos - lo) / length * ncell).astype(np.int64)
    return np.clip(c, 0, ncell - 1)


def slab_keys(pos, lo, length, ncell) -> np.ndarray:
    """Lexicographic cell index, the axis with the most occupied cells slowest (ties: the
    lower axis), the one with the fewest fastest; (N,) int64."""
    c = _cells(pos, lo, length, ncell)
    extent = c.max(axis=0) - c.min(axis=0) + 1
    a, b, d = sorted(range(3), key=lambda x: (-int(extent[x]), x))
    return (c[:, a] * ncell[b] + c[:, b]) * ncell[d] + c[:, d]


def band_keys(pos, lo, length, ncell, rows: int) -> np.ndarray:
    """The keys of the slab order (``slab_keys``) with the middle axis cut into bands of B
    cells, band by band: B the largest (>= 1) whose slab of one band holds at most ``rows``
    particles on average over the occupied cells; (N,) int64."""
    c = _cells(pos, lo, length, ncell)
    extent = c.max(axis=0) - c.min(axis=0) + 1
    a, b, d = sorted(range(3), key=lambda x: (-int(extent[x]), x))
    per_line = c.shape[0] / (int(extent[a]) * int(extent[b]))  # particles per (a, b) line
    width = max(1, int(rows // per_line))
    band, within = c[:, b] // width, c[:, b] % width
    return ((band * ncell[a] + c[:, a]) * width + within) * ncell[d] + c[:, d]


def morton_order(pos, lo, length, ncell) -> np.ndarray:
    """The permutation that sorts the particles by the Morton key of their cell, ties in their
    present order: row k of the sorted arrays is row ``order[k]`` of the present ones."""
    return np.argsort(morton_keys(pos, lo, length, ncell), kind="stable")


def best_order(pos, lo, length, ncell, off, nbj, window: int = WINDOW) -> np.ndarray:
    """Of the Morton, the slab and the band orders (``window``/2 and ``window``/4 rows a band's
    slab; ties in the present order), the permutation under which the fewest of the pairs of
    the half list (``off``, ``nbj``) lie over ``window`` rows apart (the first on a tie, the
    Morton order when the list is empty)."""
    i_of = np.repeat(np.arange(off.shape[0] - 1), np.diff(off))
    j = nbj[: i_of.size].astype(np.int64)
    best, fewest = None, np.inf
    candidates = (morton_keys(pos, lo, length, ncell), slab_keys(pos, lo, length, ncell),
                  band_keys(pos, lo, length, ncell, window // 2),
                  band_keys(pos, lo, length, ncell, window // 4))  # fmt: skip
    for keys in candidates:
        order = np.argsort(keys, kind="stable")
        rank = np.empty_like(order)
        rank[order] = np.arange(order.size)
        far = int(np.count_nonzero(np.abs(rank[j] - rank[i_of]) > window))
        if far < fewest:
            best, fewest = order, far
    return best


@njit(cache=True)
def far_fraction(off, nbj, window):
    """Fraction of the pairs of the half list (``off``, ``nbj``) whose partner lies more than
    ``window`` rows after its particle (0 for an empty list)."""
    n = off.shape[0] - 1
    far = 0
    for i in range(n):
        for k in range(off[i], off[i + 1]):
            if nbj[k] - i > window:
                far += 1
    return far / max(off[n], 1)


def sort_due(far: float, reference: float) -> bool:
    """Whether a list with ``far`` far pairs should be sorted, ``reference`` the fraction right
    after the last sort (0 if never sorted)."""
    return far > FAR_MIN and far > FAR_GROWTH * reference
