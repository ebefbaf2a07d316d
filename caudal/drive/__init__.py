"""Actuators driving the foil through springs: inertia, harmonics, compliance and energy.

Arrays in, arrays out: nothing here imports :mod:`caudal.flow`, so loads from a caudal
simulation, a measurement or CFD are treated alike. Series and parallel springs, their schedules,
and the DC motor and gearbox that turn mechanical work into battery energy
(:mod:`caudal.drive.motor`, :mod:`caudal.drive.search`) are all post-processes of one joint's
displacement and load. Equation numbers refer to the founding paper
(Section 3, Eqs. 12-40); the energy accounting is written down in ``docs/energy.md``.
"""

from __future__ import annotations

from caudal.drive.actuator import (
    actuator_load,
    actuator_position,
    actuator_power,
    paper_tuning_power,
    spring_tuning_power,
)
from caudal.drive.compliance import (
    FirstHarmonicPower,
    best_constant_compliance,
    direct_p3_compliance,
    first_harmonic_power,
)
from caudal.drive.data import detect_cycles, read_joint_columns, read_joint_csv, validate_joint_data
from caudal.drive.design import complete_design, design_joint
from caudal.drive.design_text import format_design
from caudal.drive.energy import (
    SchemeEnergy,
    foil_work,
    interval_works,
    savable_fraction,
    scheme_energy,
)
from caudal.drive.harmonics import (
    CycleWindow,
    Harmonics,
    cycle_window,
    fourier_harmonics,
    higher_harmonic_share,
)
from caudal.drive.inertia import (
    body_frame_inertial_loads,
    inertial_loads,
    inertial_loads_from_centre_of_mass,
)
from caudal.drive.joint_design import JointDesign
from caudal.drive.motor.battery import ElectricalEnergy, electrical_energy
from caudal.drive.motor.gearbox import optimal_gear_ratio
from caudal.drive.motor.model import JointMotion, Motor, battery_energies, joint_motion
from caudal.drive.optimal import OptimalSchedule, optimal_schedule
from caudal.drive.parallel import (
    SeriesParallel,
    StiffnessSchedule,
    best_constant_stiffness,
    best_series_parallel,
    least_squares_stiffness,
    optimal_stiffness_schedule,
)
from caudal.drive.schemes import SCHEMES, SERIES_SCHEMES, BestDrive, ParallelDesign
from caudal.drive.search import ElectricalDesign
from caudal.drive.series import SeriesDesign, design_series, rigid_battery_energy
from caudal.drive.variable import LawResult, deflection_bounds, variable_compliance_law

__all__ = [
    "SCHEMES",
    "SERIES_SCHEMES",
    "BestDrive",
    "ElectricalDesign",
    "ElectricalEnergy",
    "JointMotion",
    "Motor",
    "ParallelDesign",
    "SeriesDesign",
    "SeriesParallel",
    "StiffnessSchedule",
    "battery_energies",
    "best_constant_stiffness",
    "best_series_parallel",
    "electrical_energy",
    "joint_motion",
    "least_squares_stiffness",
    "optimal_gear_ratio",
    "optimal_stiffness_schedule",
    "FirstHarmonicPower",
    "Harmonics",
    "JointDesign",
    "LawResult",
    "OptimalSchedule",
    "SchemeEnergy",
    "actuator_load",
    "actuator_position",
    "actuator_power",
    "best_constant_compliance",
    "body_frame_inertial_loads",
    "complete_design",
    "deflection_bounds",
    "design_joint",
    "design_series",
    "detect_cycles",
    "direct_p3_compliance",
    "first_harmonic_power",
    "foil_work",
    "format_design",
    "fourier_harmonics",
    "cycle_window",
    "CycleWindow",
    "higher_harmonic_share",
    "inertial_loads",
    "inertial_loads_from_centre_of_mass",
    "interval_works",
    "optimal_schedule",
    "paper_tuning_power",
    "read_joint_columns",
    "read_joint_csv",
    "rigid_battery_energy",
    "savable_fraction",
    "scheme_energy",
    "spring_tuning_power",
    "validate_joint_data",
    "variable_compliance_law",
]
