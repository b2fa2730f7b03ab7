"""Whether a landing on the deck rebounds in the liquid: the impact Stokes number.

The transport laws (``deck.transport_speed``, ``transport.sliding_transport``) land the bed
with a perfectly inelastic impact. In a liquid that is a measured fact below a critical
Stokes number: a sphere driven onto a wall through a viscous liquid does not rebound at all
when St = ρ_p v d / (9 μ) < St_c ≈ 10, the lubrication film taking the whole impact, and
recovers its dry restitution only for St of several hundred (Joseph, Zenit, Hunt & Rosenwinkel
2001; Gondret, Lance & Petit 2002). ``impact_stokes_number`` gives St for each class at the
bed's landing speed (``DeckMotion.landing_speed``); where it stays below ``CRITICAL_STOKES`` the
plastic landing is the right limit and a finite restitution would change nothing.

References
----------
.. [1] Joseph, G.G., Zenit, R., Hunt, M.L., Rosenwinkel, A.M., 2001. Particle–wall collisions
   in a viscous fluid. Journal of Fluid Mechanics 433, 329–346.
.. [2] Gondret, P., Lance, M., Petit, L., 2002. Bouncing motion of spherical particles in
   fluids. Physics of Fluids 14, 643–652.
"""

from __future__ import annotations

import numpy as np

from sonoscreen.errors import check_array, check_range

#: Stokes number below which a sphere does not rebound from a wall in a liquid [-]
#: (Joseph et al. 2001, Gondret et al. 2002: no rebound observed below St ≈ 10).
CRITICAL_STOKES = 10.0


def impact_stokes_number(diameter, density, speed: float, viscosity: float) -> np.ndarray:
    """Stokes number of a sphere's impact on a wall, St = ρ_p v d / (9 μ) [-].

    Parameters
    ----------
    diameter : float or array
        d, sphere diameter [m], > 0.
    density : float or array
        ρ_p, sphere density [kg/m³], > 0 (broadcast against ``diameter``).
    speed : float
        v, normal impact speed relative to the wall [m/s], >= 0.
    viscosity : float
        μ, dynamic viscosity of the liquid in the gap [Pa·s], > 0.

    Returns
    -------
    ndarray
        St, the shape of ``diameter`` and ``density`` broadcast.

    References
    ----------
    Gondret, Lance & Petit (2002), Phys. Fluids 14, 643, their definition St = (1/9) ρ_p V D/μ.

    >>> round(float(impact_stokes_number(150e-6, 4200.0, 0.19, 1.0e-3)), 2)
    13.3
    """
    d = check_array("diameter", diameter, 0.0, low_open=True, unit="m")
    rho = check_array("density", density, 0.0, low_open=True, unit="kg/m³")
    v = check_range("speed", speed, 0.0, unit="m/s")
    mu = check_range("viscosity", viscosity, 0.0, low_open=True, unit="Pa s")
    return rho * v * d / (9.0 * mu)


__all__ = ["CRITICAL_STOKES", "impact_stokes_number"]
