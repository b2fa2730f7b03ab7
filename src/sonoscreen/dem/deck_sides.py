"""The deck as four contacts: the webs on each side of a sphere's aperture (``Deck.sides``).

``dem.deck``'s kernel gives one contact per wall, with the nearest point of the whole deck,
so a sphere touching two to four features at once (an oversize sphere on an aperture's
edges, a sphere in a concave corner) is pushed by the nearest alone. Here the deck's solid
is cut into disjoint convex pieces, each a contact of its own with its own history:

- the *long webs*, boxes running along u over the whole panel (n ∈ [−t, 0]), one at each
  side of the sphere's aperture cell along v (``piece`` 1: the lower, 2: the upper);
- the *cross segments*, the cross webs cut between the long webs: boxes spanning the aperture's
  v-interval, one at each side of the cell along u (``piece`` 3: the lower, 4: the upper).

Their union is the deck's solid, and they touch only at *seams*: a long web's side face where
a cross segment meets it (its u within a cross web's), and a cross segment's two end faces.
A seam is inside the solid, so a contact whose nearest point lies on one is dropped: a long
web's when the nearest point is on a side face (v clamped) with u over a cross web, a cross
segment's when v lies outside its interval (an end face). So a sphere on the flat top touches
one piece, also across the crossings (no ghost contact at the joins), one resting in an aperture
touches its four edges, and the smallest distance over the four pieces is that of the whole
deck wherever a centre lies outside the solid (tested against ``dem.deck.deck_walls``).

A side face on the panel's edge is no seam. A dropped contact returns ``NO_CONTACT`` as its
distance, so a piece's distance is not a distance function across a seam: the pieces are not
``skippable`` for ``dem.wall_near`` and are evaluated for every particle. A contact that moves
across a seam passes from one piece to the next and starts a new tangential history there (as
at a mesh's triangle edges).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: The distance of a dropped contact [m]: farther than any sphere's radius.
NO_CONTACT = 1e30
#: The pieces (``Deck.piece``): 1, 2 the long webs below and above along v; 3, 4 the cross
#: segments below and above along u.
PIECES = (1, 2, 3, 4)


@njit(cache=True, inline="always")
def aperture_cell(params, base, x):
    """The aperture cell of x along one lattice axis (its aperture's index, clipped to the
    panel) and that aperture's interval [m]."""
    c = params[base]
    p = params[base + 1]
    h = params[base + 2]
    n = params[base + 4]
    i = np.floor((x - c) / p + 0.5)
    if n < math.inf:
        i = min(max(i, 0.0), n - 1.0)
    hc = c + i * p
    return i, hc - h, hc + h


@njit(cache=True, inline="always")
def _web(params, base, i, side):
    """The interval [m] of the web on ``side`` (0 below, 1 above) of aperture i along one
    lattice axis; the outermost webs reach the panel's edges."""
    c = params[base]
    p = params[base + 1]
    w = params[base + 3]
    n = params[base + 4]
    k = i + side  # web k lies between apertures k − 1 and k
    centre = c + (k - 0.5) * p
    lo = centre - 0.5 * w
    hi = centre + 0.5 * w
    if n < math.inf:
        if k == 0.0:
            lo = params[base + 5]
        if k == n:
            hi = params[base + 6]
    return lo, hi


@njit(cache=True)
def side_contact(piece, params, axis_u, axis_v, thick, pu, pv, pn):
    """(distance [m], normal (u, v, n)) of ``piece`` for a centre at (pu, pv, pn) in the deck's
    frame (module docstring); ``axis_u``, ``axis_v`` the offsets of the lattice rows in
    ``params`` (``dem.deck``), ``thick`` t [m]. Inside the piece: minus the depth to its nearest
    exterior face, with that face's normal; a seam: ``NO_CONTACT``."""
    iu, hu_lo, hu_hi = aperture_cell(params, axis_u, pu)
    iv, hv_lo, hv_hi = aperture_cell(params, axis_v, pv)
    u_lo = params[axis_u + 5]
    u_hi = params[axis_u + 6]
    if piece <= 2:  # a long web: v within [lo, hi], u over the panel
        lo, hi = _web(params, axis_v, iv, piece - 1)
        at_crossing = not (hu_lo <= pu <= hu_hi)
        cu = min(max(pu, u_lo), u_hi)
        cv = min(max(pv, lo), hi)
        edge = (cv == lo and lo == params[axis_v + 5]) or (cv == hi and hi == params[axis_v + 6])
        if cv != pv and at_crossing and not edge:  # a side face where a cross segment joins
            return NO_CONTACT, 0.0, 0.0, 1.0
    else:  # a cross segment: u within [lo, hi], v within the aperture's interval
        if not (hv_lo < pv < hv_hi):
            return NO_CONTACT, 0.0, 0.0, 1.0
        lo, hi = _web(params, axis_u, iu, piece - 3)
        at_crossing = False
        cu = min(max(pu, lo), hi)
        cv = pv
    cn = min(max(pn, -thick), 0.0)
    du = pu - cu
    dv = pv - cv
    dn = pn - cn
    d2 = du * du + dv * dv + dn * dn
    if d2 > 0.0:
        d = math.sqrt(d2)
        return d, du / d, dv / d, dn / d
    # inside the piece: the nearest face that is not a seam
    d, su, sv, sn = -pn, 0.0, 0.0, 1.0  # through the top
    if pn + thick < d:
        d, su, sv, sn = pn + thick, 0.0, 0.0, -1.0
    if piece <= 2:  # the panel's ends, and the side faces that are not seams
        a_lo, a_hi = pu - u_lo, u_hi - pu
        b_lo = pv - lo if (not at_crossing or lo == params[axis_v + 5]) else math.inf
        b_hi = hi - pv if (not at_crossing or hi == params[axis_v + 6]) else math.inf
    else:  # the faces towards the apertures along u (or the panel's ends)
        a_lo, a_hi, b_lo, b_hi = pu - lo, hi - pu, math.inf, math.inf
    if a_lo < d:
        d, su, sv, sn = a_lo, -1.0, 0.0, 0.0
    if a_hi < d:
        d, su, sv, sn = a_hi, 1.0, 0.0, 0.0
    if b_lo < d:
        d, su, sv, sn = b_lo, 0.0, -1.0, 0.0
    if b_hi < d:
        d, su, sv, sn = b_hi, 0.0, 1.0, 0.0
    return -d, su, sv, sn
