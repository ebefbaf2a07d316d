"""A fin's mass and inertia, whole or per metre of span by the key's name (foil.fin_mass,
foil.fin_inertia against foil.mass, foil.inertia): a flat plate's against the closed-form
integrals over the span of docs/case-file.md, the keys' rules, and what a run takes from them."""

from __future__ import annotations

import math

import numpy as np
import pytest

import caudal
from caudal.config.overrides import update_case
from caudal.config.parse import case_from_dict
from caudal.errors import CaseError
from caudal.flow.planform import Planform
from caudal.simulation.free_fin import fin_coupled_settings

T, RHO = 2e-3, 1250.0
"""A 2 mm printed plate [m, kg/m^3]."""


def _closed_form(planform: Planform, pivot: float) -> tuple[float, float, float]:
    """docs/case-file.md, "A fin's mass and inertia": fin_mass, fin_inertia, x_cg."""
    b, c0, lam = planform.span, planform.root_chord, planform.taper
    if planform.shape == "elliptic":
        c1, c2, c3 = math.pi * b * c0 / 4, 2 * b * c0**2 / 3, 3 * math.pi * b * c0**3 / 16
    else:  # rectangular: lambda = 1
        c1, c2, c3 = (b * c0**n * sum(lam**k for k in range(n + 1)) / (n + 1)
                      for n in (1, 2, 3))
    mass = RHO * T * c1
    inertia = RHO * T * ((1 / 12 + (0.5 - pivot) ** 2) * c3 + T**2 * c1 / 12)
    return mass, inertia, (pivot - 0.5) * c2 / c1


@pytest.mark.parametrize("planform", [
    Planform(0.14, 0.07, "tapered", 0.4), Planform(0.3, 0.1, "tapered", 0.05),
    Planform(0.064, 0.0179, "elliptic"), Planform(0.2, 0.1)])
@pytest.mark.parametrize("pivot", [0.0, 1 / 3, 1.0])
def test_a_plates_mass_and_inertia_are_the_closed_form_integrals(planform: Planform,
                                                                 pivot: float) -> None:
    plate = planform.plate(T, RHO, pivot)
    mass, inertia, x_cg = _closed_form(planform, pivot)
    assert plate.mass == pytest.approx(mass, rel=1e-12)
    assert plate.inertia == pytest.approx(inertia, rel=1e-12)
    assert plate.x_cg == pytest.approx(x_cg, rel=1e-12, abs=1e-15)
    assert plate.mass == pytest.approx(RHO * T * planform.area, rel=1e-12)


def test_the_per_metre_keys_overestimate_an_elliptic_plates_inertia_by_a_third() -> None:
    """docs/case-file.md: the root section's m c^2/3 with the mean mass per metre, times the
    span, against the integral (leading-edge pivot, thin plate)."""
    fin = Planform(0.064, 0.0179, "elliptic")
    plate = fin.plate(1e-9, RHO, 0.0)
    uniform = plate.mass / fin.span * fin.root_chord**2 / 3 * fin.span
    assert uniform / plate.inertia == pytest.approx(4 / 3, rel=1e-9)


TAPERED = {"span": 0.14, "chord": 0.07, "planform": "tapered", "taper": 0.4}


def test_a_fins_whole_keys_are_its_mass_and_inertia() -> None:
    plate = Planform(0.14, 0.07, "tapered", 0.4).plate(T, RHO, 0.25)
    case = case_from_dict({"foil": {**TAPERED, "pivot": 0.25, "fin_mass": plate.mass,
                                    "fin_inertia": plate.inertia, "x_cg": plate.x_cg},
                           "joints": {"yaw": {"mode": "free", "parallel_stiffness": 1.0}},
                           "motion": {"frequency": 1.0}})
    assert case.foil.mass is None and case.foil.inertia is None
    assert case.foil.fin_mass_inertia() == (plate.mass, plate.inertia)
    assert case.foil.per_metre_mass_inertia() == pytest.approx(
        (plate.mass / 0.14, plate.inertia / 0.14), rel=1e-15)
    inertia = fin_coupled_settings(case).inertia  # the free joint's equation of motion
    assert (inertia.mass, inertia.inertia, inertia.x_cg) == (plate.mass, plate.inertia,
                                                             plate.x_cg)
    again = case_from_dict(case.to_dict())  # the resolved case reads back as itself
    assert again == case and "mass" not in case.to_dict()["foil"]
    # the per-metre keys, uniform along the span: times the span
    uniform = case_from_dict({"foil": {**TAPERED, "mass": 0.2, "inertia": 1e-4}})
    assert uniform.foil.fin_mass_inertia() == pytest.approx((0.2 * 0.14, 1e-4 * 0.14),
                                                            rel=1e-15)
    # a --set of the whole fin's keys replaces the file's per-metre ones
    swapped = update_case(uniform, {"foil.fin_mass": 0.01, "foil.fin_inertia": 2e-6})
    assert swapped.foil.fin_mass_inertia() == (0.01, 2e-6) and swapped.foil.mass is None


@pytest.mark.parametrize(("foil", "key", "words"), [
    ({"fin_mass": 0.01, "fin_inertia": 1e-6}, "foil.fin_mass", "needs foil.span"),
    ({**TAPERED, "fin_mass": 0.01}, "foil.fin_mass", "needs foil.fin_inertia"),
    ({**TAPERED, "fin_inertia": 1e-6, "inertia": 1e-4}, "foil.inertia",
     "conflicts with foil.fin_inertia"),
    ({**TAPERED, "fin_mass": 0.01, "fin_inertia": 1e-6, "mass": 0.2}, "foil.mass",
     "conflicts with foil.fin_mass"),
    ({**TAPERED, "fin_mass": 0.01, "inertia": 1e-4}, "foil.fin_mass", "both the whole fin's"),
    ({**TAPERED, "fin_mass": -1.0, "fin_inertia": 1e-6}, "foil.fin_mass", ">= 0"),
])
def test_whole_and_per_metre_keys_are_never_mixed(foil: dict, key: str, words: str) -> None:
    with pytest.raises(CaseError, match=words) as err:
        case_from_dict({"foil": foil})
    assert err.value.key == key


def test_a_run_takes_the_whole_fins_keys() -> None:
    """Strips of the 2-D section side by side: the fin's keys as the per-metre ones times the
    span give the same run, bit for bit up to the product's rounding."""
    fast = {"cycles": 3, "average_cycles": 1, "steps_per_cycle": 32}
    strip = {"span": 0.3, "mass": 0.8, "inertia": 5e-4, "x_cg": -0.01}
    per_metre = caudal.run(case_from_dict({"numerics": fast, "foil": strip,
                                           "physics": {"finite_span": "strip"}}))
    whole = caudal.run(case_from_dict({"numerics": fast, "physics": {"finite_span": "strip"},
                                       "foil": {"span": 0.3, "x_cg": -0.01, "fin_mass": 0.24,
                                                "fin_inertia": 1.5e-4}}))
    a, b = per_metre.simulation, whole.simulation
    for name in ("inertial_force", "inertial_moment"):
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), rtol=1e-12,
                                   atol=1e-12 * np.max(np.abs(getattr(a, name))))
    assert float(whole.power) == pytest.approx(float(per_metre.power), rel=1e-12)
