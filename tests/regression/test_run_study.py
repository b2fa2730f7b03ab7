"""The figures ``docs/run.md`` quotes for the study's case (``sonoscreen run``, defaults).

The job is deterministic; the tolerances allow for rounding in other BLAS/LAPACK builds and
in the least-squares stopping point (the fit stops at relative changes of 1e-14).
"""

import numpy as np
import pytest

from sonoscreen.config.run import RunCase
from sonoscreen.scenario.run import run


@pytest.fixture(scope="module")
def record():
    return run(RunCase())


def test_calibration_on_y2(record):
    cal = record.calibration
    assert cal.r2 == pytest.approx(0.527, abs=0.005)
    assert cal.rmse == pytest.approx(2.67, abs=0.02)
    assert cal.max_deviation == pytest.approx(5.46, abs=0.05)
    assert cal.coefficients.floc_fraction == pytest.approx(0.0875, abs=0.001)
    assert cal.standard_errors["floc_fraction"] == pytest.approx(0.0083, abs=0.0005)


def test_prediction_against_y1(record):
    assert record.study_mean_gain == pytest.approx(3.182, abs=1e-9)
    assert record.mean_gain == pytest.approx(4.16, abs=0.05)
    assert record.mean_gain_se == pytest.approx(0.99, abs=0.05)
    assert record.prediction_r2 == pytest.approx(0.45, abs=0.03)
    assert record.prediction_max_deviation == pytest.approx(4.70, abs=0.1)
    gain = record.with_ultrasound - record.without
    # gain at x = 2, 6 and 10 of Fig. 7
    np.testing.assert_allclose(gain[[0, 8, 16]], [7.30, 4.14, 3.87], atol=0.1)


def test_landings_are_plastic_in_the_liquid(record):
    """docs/run.md, "The transport law": the impact Stokes number of the landings stays at or
    below about St_c = 10 (no rebound) over Fig. 7's amplitudes; largest 10.6 at x = 8.5-9."""
    pts = record.points()
    st = np.array([p["impact_stokes_max"] for p in pts])
    x = np.array([p["x"] for p in pts])
    assert st.max() == pytest.approx(10.6, abs=0.05)
    assert x[st.argmax()] in (8.5, 9.0)
    assert st[x <= 6.5].max() == pytest.approx(5.3, abs=0.05)
    table = [2, 3, 4, 5, 6, 6.5, 7, 8, 9, 10]
    k = [int(np.flatnonzero(x == xi)[0]) for xi in table]
    speed = [pts[i]["landing_speed"] for i in k]
    np.testing.assert_allclose(
        speed, [0.052, 0.136, 0.183, 0.189, 0.141, 0.121, 0.239, 0.358, 0.379, 0.331], atol=5e-4
    )
    want = [1.5, 3.8, 5.1, 5.3, 3.9, 3.4, 6.7, 10.0, 10.6, 9.3]
    np.testing.assert_allclose(st[k], want, atol=0.05)


def test_acoustic_state_and_mechanism(record):
    st = record.acoustics.state
    assert st.acoustic_power == pytest.approx(225.0)
    assert st.cavitating
    assert st.energy_dose == pytest.approx(1.119e6, rel=1e-3)
    assert st.bed_energy_density == pytest.approx(29.8, abs=0.1)
    no, us = record.reference
    assert (no.floc_fraction, us.floc_fraction) == pytest.approx((0.0875, 0.0453), abs=5e-4)
    assert (no.relative_viscosity, us.relative_viscosity) == pytest.approx((4.20, 3.87), abs=0.01)
    assert (100 * no.efficiency, 100 * us.efficiency) == pytest.approx((90.9, 95.0), abs=0.1)


def test_effect_by_effect_and_power_sweep(record):
    import dataclasses

    from sonoscreen.scenario.run import acoustic_chain, build_screen
    from sonoscreen.screening.ultrasound import AcousticState
    from sonoscreen.screening.wet_screen import efficiency_curve, operating_point

    screen, stream = build_screen(record.case)
    c, st = record.calibration.coefficients, record.acoustics.state
    a = np.array([2.0, 6.0, 8.0, 10.0]) * 1e-4
    base = efficiency_curve(screen, a, c, AcousticState.silent())
    flocs = efficiency_curve(screen, a, c, dataclasses.replace(st, bed_energy_density=0.0))
    field = efficiency_curve(screen, a, c, dataclasses.replace(st, energy_dose=0.0))
    np.testing.assert_allclose(100 * (flocs - base), [7.66, 4.46, 5.01, 5.08], atol=0.1)
    np.testing.assert_allclose(100 * (field - base), [-0.42, -0.57, -1.80, -1.38], atol=0.1)
    eta = [
        100
        * operating_point(
            screen, 6e-4, c, acoustic_chain(record.case, screen, stream, p).state
        ).efficiency
        for p in (0.0, 100.0, 200.0, 300.0)
    ]
    np.testing.assert_allclose(eta, [90.9, 92.6, 93.9, 95.0], atol=0.1)


def test_transport_law_of_the_case(record):
    """The default case runs the slide-hop law (μ = 0.5); at x = 6 its speed is the slide-hop
    point mass's, 0.157 m/s against the no-slip hop's 0.111 m/s, with the same landings."""
    from sonoscreen.screening.kinetic.deck import transport_speed

    s = record.screen
    assert (s.transport, s.deck_friction) == ("slide-hop", 0.5)
    no = record.reference[0]
    hop = transport_speed(6e-4, s.frequency, s.throw_angle, s.deck_angle)
    assert (no.motion.speed, hop.speed) == pytest.approx((0.157, 0.111), abs=5e-4)
    landings = no.motion.trials_per_length * no.motion.speed
    assert landings == pytest.approx(hop.trials_per_length * hop.speed, rel=1e-6)


def test_other_quoted_figures(record):
    cal = record.calibration
    c, se = cal.coefficients, cal.standard_errors
    assert (c.diffusion, se["diffusion"]) == pytest.approx((9.0e-3, 3.6e-2), rel=0.03)
    assert (c.presentation, se["presentation"]) == pytest.approx((19.9, 67.0), rel=0.03)
    assert cal.correlation[0, 1] == pytest.approx(0.998, abs=0.001)
    st = record.acoustics.state
    assert st.source_pressure_amplitude == pytest.approx(15.8e5, rel=3e-3)
    assert st.collapse_ratio == pytest.approx(15.2, abs=0.1)
    assert record.acoustics.attenuation.results[0].penetration_depth == pytest.approx(
        0.064, abs=5e-4
    )
    heads = [100 * r.undersize.head_grade for r in record.products]
    assert heads == pytest.approx([52.31, 52.33], abs=0.005)
    from sonoscreen.screening.kinetic.deck import transport_speed

    s = record.screen
    gammas = [
        transport_speed(a, s.frequency, s.throw_angle, s.deck_angle).throw_number
        for a in (2e-4, 1e-3)
    ]
    assert gammas == pytest.approx([1.47, 7.37], abs=0.01)
    no = record.reference[0]
    assert no.kinetic.partition[2:].max() < 8e-3  # free fines: 99.3-100 % pass at x = 6
    # κ < V/2 for the near-mesh class only (segregation outruns its mesh), κ > V/2 for the
    # two finer ones; mesh layer V d/D about 1 (0.73-0.97)
    np.testing.assert_allclose(2 * no.kappa[2:] / no.V[2:], [0.211, 1.57, 3.97], rtol=0.01)
    pe = no.V * record.screen.sizes / no.D
    np.testing.assert_allclose(pe[2:], [0.97, 0.86, 0.73], atol=0.01)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("changes", "cal_r2", "gain", "r2_y1"),
    [
        ({"amplitude": {"unit": 0.8e-4}}, 0.755, 3.80, 0.435),
        ({"amplitude": {"unit": 1.2e-4}}, 0.589, 4.52, 0.281),
        ({"screen": {"aperture": 106e-6}}, 0.466, 4.40, 0.175),
        ({"ultrasound": {"gas_volume_fraction": 0.0}}, 0.527, -3.96, -5.62),
        ({"model": {"transport": "hop"}}, 0.511, 4.21, 0.420),
    ],
)
def test_sensitivity_to_the_choices(changes, cal_r2, gain, r2_y1):
    rec = run(RunCase.model_validate(changes))
    assert rec.calibration.r2 == pytest.approx(cal_r2, abs=0.005)
    assert rec.mean_gain == pytest.approx(gain, abs=0.05)
    assert rec.prediction_r2 == pytest.approx(r2_y1, abs=max(0.03, 0.01 * abs(r2_y1)))
    if not changes.get("ultrasound", {}).get("gas_volume_fraction", 1.0):
        assert not rec.acoustics.state.cavitating
        assert rec.acoustics.attenuation.results[0].penetration_depth == pytest.approx(
            0.43, abs=0.005
        )
        assert rec.acoustics.state.bed_energy_density == pytest.approx(164.0, abs=0.5)
