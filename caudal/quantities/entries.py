"""Every registered output quantity: name, unit, long name, the paper's equation and symbol.

Importing this module fills :data:`caudal.quantities.registry.QUANTITIES` (the package
:mod:`caudal.quantities` does, so every reader of the registry sees all of it). Adding a
quantity is one line in :data:`_ENTRIES` (or one call of
:func:`~caudal.quantities.registry.register` beside the code that computes it).
"""

from __future__ import annotations

from caudal.quantities.registry import JOINTS, register

__all__ = ["CHECKS"]


_LOAD = {"lateral": "N/m", "rotational": "N m/m"}
_DISPLACEMENT = {"lateral": "m", "rotational": "rad"}
_COMPLIANCE = {"lateral": "m/(N/m)", "rotational": "rad/(N m/m)"}
_STIFFNESS = {"lateral": "(N/m)/m", "rotational": "(N m/m)/rad"}
_GEAR = {"lateral": "rad/m", "rotational": "1"}

# name, unit, long name, equation, symbol
_ENTRIES: tuple[tuple[str, str, str, str, str], ...] = (
    # --- performance (caudal.simulation.metrics) -------------------------------------------
    ("C_T", "1", "thrust coefficient, mean thrust / (rho U^2 c / 2)", "Eq. 5", "C_T"),
    ("C_P", "1", "input power coefficient, mean power / (rho U^3 c / 2)", "Eq. 6", "C_P"),
    ("efficiency", "1", "propulsive efficiency C_T / C_P", "Eq. 7", "eta"),
    ("St", "1", "Strouhal number on the sway amplitude, f 2 h0 / U", "Eq. 8", "St"),
    ("St_TE", "1", "Strouhal number on the trailing-edge excursion, f A_TE / U", "Eq. 9",
     "St_TE"),
    ("thrust", "N/m", "mean thrust on the foil per unit span", "Eq. 3", "X_mean"),
    ("power", "W/m", "mean power delivered to the fluid per unit span", "Eq. 4", "P"),
    ("alpha_max_deg", "deg", "largest angle of attack at the pivot over the averaged cycles",
     "", "alpha_max"),
    ("lesp_max", "1", "largest leading-edge suction parameter |LESP| over the averaged cycles",
     "", "LESP_max"),
    ("te_excursion", "m", "peak-to-peak lateral excursion of the trailing edge A_TE", "Eq. 9",
     "A_TE"),
    ("Y_mean", "N/m", "mean lateral hydrodynamic force per unit span", "", "Y_mean"),
    ("M_mean", "N m/m", "mean hydrodynamic moment about the pivot per unit span", "", "M_mean"),
    ("Y1_amplitude", "N/m", "amplitude of the first harmonic of the lateral force", "Eq. 25",
     "Y1"),
    ("Y1_phase_deg", "deg", "phase of the first harmonic of the lateral force against the sway",
     "Eq. 25", "phi_Y1"),
    ("M1_amplitude", "N m/m", "amplitude of the first harmonic of the moment about the pivot",
     "Eq. 27", "M1"),
    ("M1_phase_deg", "deg", "phase of the first harmonic of the moment against the sway",
     "Eq. 27", "phi_M1"),
    ("C_L", "1", "final lift coefficient of an impulsively started foil", "", "C_L"),
    ("C_D", "1", "final drag coefficient of an impulsively started foil", "", "C_D"),
    ("C_M", "1", "final moment coefficient about the pivot, M / (rho U^2 c^2 / 2)", "", "C_M"),
    ("chords_travelled", "1", "distance travelled in chords at the end of the run", "", "s"),
    # --- derived motion (caudal.config) -------------------------------------------------------
    ("frequency_hz", "Hz", "oscillation frequency f", "", "f"),
    ("theta0_deg", "deg", "yaw amplitude theta0", "", "theta0"),
    ("h0", "m", "sway amplitude of the pivot h0", "", "h0"),
    ("period", "s", "oscillation period T = 1 / f", "", "T"),
    # --- numerics (caudal.simulation) -------------------------------------------------------
    ("numerics.time_step", "s", "time step of the flow simulation", "", "dt"),
    ("numerics.steps", "1", "number of time steps", "", "steps"),
    ("numerics.cycles_run", "1", "motion cycles run (fewer than numerics.cycles when the run "
     "stopped once periodic)", "", "cycles"),
    ("numerics.vortices_at_end", "1", "number of wake vortices at the end of the run", "", "N"),
    ("numerics.vortices_merged", "1", "number of wake vortices merged away by the wake management",
     "", "merged"),
    ("numerics.body_hits", "1", "number of wake vortices that reached the body and were removed",
     "", "hits"),
    ("numerics.wall_seconds", "s", "wall time of the flow simulation", "", "wall"),
    # --- spring design of one joint (caudal.drive, caudal.simulation.design_summary) ----------
    ("feasible", "1", "1 if the optimum constant compliance C_op lies within the bounds",
     "Eq. 36", "feasible"),
    ("savable_fraction", "1", "paper's savable energy of the rigid drive, 2|W-| / (W+ + |W-|)",
     "Fig. 4", "savable"),
    ("foil_work", "J/m", "work done on the foil per cycle per unit span", "", "W_foil"),
    ("tuning_cost", "", "cost model of the compliance-tuning mechanism (a label)", "", ""),
    ("load_higher_harmonic_share", "1",
     "share of the higher harmonics in the amplitude of the actuator load", "", "higher"),
    ("law_fraction_negative", "1",
     "fraction of the cycle where the paper's law asks for a negative compliance", "Eq. 39", ""),
    ("law_fraction_lower", "1",
     "fraction of the cycle where the paper's law sits at the lower compliance bound", "Eq. 39",
     ""),
    ("law_fraction_upper", "1",
     "fraction of the cycle where the paper's law sits at the upper compliance bound", "Eq. 39",
     ""),
    # --- energy of one drive scheme (caudal.drive.energy.SchemeEnergy) -----------------------
    ("positive_work", "J/m", "positive actuator work per cycle per unit span", "Eq. 28", "W+"),
    ("negative_work", "J/m", "negative actuator work per cycle per unit span", "Eq. 28", "W-"),
    ("net_work", "J/m", "net actuator work per cycle per unit span", "Eq. 28", "W"),
    ("tuning_work", "J/m", "net work of the compliance-tuning mechanism per cycle", "Eq. 40",
     "W_tune"),
    ("tuning_positive_work", "J/m", "positive work of the compliance-tuning mechanism per cycle",
     "Eq. 40", "W_tune+"),
    ("saved_fraction", "1",
     "energy saved against the rigid drive, 1 - cost / W+_rigid (no regeneration)", "", "saved"),
    ("saved_fraction_absolute", "1",
     "energy saved against the rigid drive when negative work costs as much as positive work",
     "", "saved_abs"),
    ("saved_fraction_regenerative", "1",
     "energy saved against the rigid drive by an ideal regenerative drive", "", "saved_regen"),
    ("parallel_feasible", "1", "1 if the least-work constant parallel stiffness lies within "
     "the bounds", "", "feasible_k"),
    # --- battery energy of one drive scheme (caudal.drive.motor.ElectricalEnergy) ----------
    ("electrical.energy", "J", "battery energy per cycle, drawn - recovered", "", "E_bat"),
    ("electrical.drawn", "J", "energy the battery delivers per cycle", "", "E_drawn"),
    ("electrical.recovered", "J", "energy the battery takes back per cycle (regeneration)", "",
     "E_rec"),
    ("electrical.mechanical", "J", "net work of the actuator on its joint per cycle, whole span",
     "Eq. 28", "W_mech"),
    ("electrical.copper_loss", "J", "winding (copper) loss R i^2 per cycle", "", "E_Cu"),
    ("electrical.friction_loss", "J", "Coulomb and viscous friction loss of the motor per cycle",
     "", "E_fr"),
    ("electrical.gear_loss", "J", "gearbox loss per cycle", "", "E_gear"),
    ("electrical.braking_loss", "J", "negative electrical energy not regenerated per cycle",
     "", "E_brake"),
    ("electrical.tuning", "J", "battery energy drawn by the spring-tuning mechanism per cycle",
     "", "E_tune"),
    ("electrical.rms_torque", "N m", "root mean square motor torque", "", "tau_rms"),
    ("electrical.peak_torque", "N m", "peak motor torque", "", "tau_peak"),
    ("electrical.peak_speed", "rad/s", "peak motor speed", "", "omega_peak"),
    ("electrical.rms_current", "A", "root mean square winding current", "", "i_rms"),
    ("electrical.peak_current", "A", "peak winding current", "", "i_peak"),
    ("electrical.peak_voltage", "V", "peak terminal voltage", "", "V_peak"),
    ("electrical.over_nominal_torque", "1", "1 if the RMS torque exceeds the motor's "
     "nominal_torque", "", ""),
    ("electrical.over_max_speed", "1", "1 if the peak speed exceeds the motor's max_speed", "",
     ""),
    ("electrical.over_supply_voltage", "1", "1 if the peak voltage exceeds the motor's "
     "supply_voltage", "", ""),
    ("electrical.over_max_current", "1", "1 if the peak current exceeds the motor's "
     "max_current", "", ""),
    ("electrical.energy_per_metre", "J/m", "battery energy per metre travelled", "", "E_bat/L"),
    ("electrical.saved_fraction", "1", "battery energy saved against the rigid drive", "",
     "saved_bat"),
    ("electrical.schedule", "", "how the scheme's spring was chosen (a label)", "", ""),
    ("electrical.gear_ratio_at_bound", "1", "1 if the optimal gear ratio hit its search bound",
     "", ""),
    ("best.scheme", "", "cheapest drive scheme of the joint (a label)", "", ""),
    ("best.basis", "", "what the best scheme minimises: battery or mechanical (a label)", "",
     ""),
    ("best.scheme_index", "1", "position of the best scheme in caudal.drive.SCHEMES (rigid, "
     "constant, variable, optimal, parallel, parallel_variable, series_parallel, "
     "series_parallel_variable)", "", "best"),
    ("best.energy", "J", "battery energy per cycle of the best scheme", "", "E_bat"),
    ("best.cost", "J/m", "charged mechanical cost per cycle of the best scheme", "", "cost"),
    ("best.saved_fraction", "1", "saving of the best scheme against the rigid drive", "",
     "saved"),
    ("best.power", "W", "mean battery power of the best scheme, energy per cycle / period", "",
     "P_bat"),
    ("best.min_saving", "1", "least saving over a simpler mechanism that buys a more complex one",
     "", "min_saving"),
    ("best.passed_up", "", "cheapest scheme, when its saving was below min_saving (a label)",
     "", ""),
    ("best.passed_up_saving", "1", "what the passed-up scheme would save against the best one",
     "", "passed_up"),
    ("best.gear_ratio_at_bound", "1", "1 if the best scheme's gear ratio is a limit of the "
     "search (no optimum)", "", ""),
    # --- the paper study's table (caudal.paper.study, `caudal reproduce`) --------------------
    ("savable", "1", "paper's savable energy of the rigid drive, 2|W-| / (W+ + |W-|)", "Fig. 4",
     "savable"),
    ("saved", "1", "energy saved against the rigid drive, 1 - cost / W+_rigid", "Fig. 4",
     "saved"),
    ("higher_harmonics", "1", "share of the higher harmonics in the actuator load", "", ""),
    ("negative_asked", "1", "fraction of the cycle where the paper's law asks for C < 0",
     "Eq. 39", ""),
    ("scheme.cost", "J/m", "positive actuator and tuning work per cycle per unit span", "",
     "cost"),
    # --- cycle.csv (caudal.simulation.CaseResult.cycle_signals) ------------------------------
    ("scheme.power", "W/m", "actuator power over one cycle, interval mean", "Eq. 28", "P_a"),
    ("scheme.tuning_power", "W/m", "power of the compliance-tuning mechanism over one cycle, "
     "interval mean", "Eq. 40", "P_tune"),
    # --- timeseries.csv (caudal.simulation.CaseResult.timeseries) ----------------------------
    ("t", "s", "time", "", "t"),
    ("h", "m", "sway (lateral) position of the pivot", "", "h"),
    ("theta", "rad", "yaw angle, counter-clockwise from +X", "", "theta"),
    ("X", "N/m", "hydrodynamic force on the foil along +X (thrust > 0) per unit span", "Eq. 3",
     "X"),
    ("Y", "N/m", "hydrodynamic force on the foil along +Y per unit span", "", "Y"),
    ("M", "N m/m", "hydrodynamic moment on the foil about the pivot, counter-clockwise, per unit "
     "span", "", "M"),
    ("hdot", "m/s", "sway velocity of the pivot", "", "hdot"),
    ("thetadot", "rad/s", "yaw rate", "", "thetadot"),
    ("te_y", "m", "lateral position of the trailing edge", "Eq. 9", "y_TE"),
    ("shed_gamma", "m^2/s", "circulation shed in the step (both edges)", "", "Gamma_shed"),
    ("leading_gamma", "m^2/s", "circulation the leading edge shed in the step "
     "(physics.leading_edge_shedding)", "", "Gamma_LE"),
    ("lesp", "1", "leading-edge suction parameter (Ramesh et al. 2014; caudal.flow.leading_edge)",
     "", "LESP"),
    ("F_i", "N/m", "lateral inertial force of the foil's own mass", "Eqs. 12-17, 20", "F_i"),
    ("M_i", "N m/m", "inertial moment of the foil's own mass about the pivot", "Eqs. 14, 21",
     "M_i"),
    ("F_a", "N/m", "lateral actuator force with a rigid connection, F_i - Y", "Eq. 20", "F_a"),
    ("M_a", "N m/m", "rotational actuator moment with a rigid connection, M_i - M", "Eq. 21",
     "M_a"),
    ("P_al_rigid", "W/m", "lateral actuator power with a rigid connection, F_a hdot", "Eq. 28",
     "P_al"),
    ("P_ar_rigid", "W/m", "rotational actuator power with a rigid connection, M_a thetadot",
     "Eq. 28", "P_ar"),
    ("h_a", "m", "lateral actuator position with the best constant spring, h + C F_a",
     "Eq. 18", "h_a"),
    ("theta_a", "rad", "rotational actuator position with the best constant spring, "
     "theta + C M_a", "Eq. 19", "theta_a"),
    ("P_al_constant", "W/m", "lateral actuator power with the best constant spring", "Eq. 28",
     "P_al"),
    ("P_ar_constant", "W/m", "rotational actuator power with the best constant spring", "Eq. 28",
     "P_ar"),
    ("I_al_rigid", "A", "sway motor current, rigid drive at its gear ratio ([drive.sway])", "",
     "i_l"),
    ("V_al_rigid", "V", "sway motor terminal voltage, rigid drive at its gear ratio", "", "V_l"),
    ("P_bl_rigid", "W", "battery power of the sway motor, rigid drive at its gear ratio (whole "
     "span)", "", "P_bat,l"),
    ("I_ar_rigid", "A", "yaw motor current, rigid drive at its gear ratio ([drive.yaw])", "",
     "i_r"),
    ("V_ar_rigid", "V", "yaw motor terminal voltage, rigid drive at its gear ratio", "", "V_r"),
    ("P_br_rigid", "W", "battery power of the yaw motor, rigid drive at its gear ratio (whole "
     "span)", "", "P_bat,r"),
)

for _entry in _ENTRIES:
    register(*_entry)

CHECKS: dict[str, str] = {
    "impulse_pressure": "impulse and surface-pressure loads disagree",
    "kutta": "Kutta condition not met at the trailing edge",
    "kelvin": "total circulation not conserved (Kelvin's theorem)",
    "vortex_speed": "a wake vortex moves far faster than any point of the body",
    "periodicity": "the loads of the last two cycles differ",
    "symmetry": "the loads do not repeat mirrored half a cycle later, as the symmetric foil's "
                "motion does",
    "power_balance": "the thrust power exceeds the power delivered to the fluid (the wake "
                     "would give energy back)",
}
"""The run checks (:mod:`caudal.simulation.checks`, which holds their tolerances): name ->
what a residual beyond its tolerance means; ``summary.json`` holds them as ``checks.<name>``."""
_REALISED = {
    "h_amplitude": ("m", "realised sway: first-harmonic amplitude against cos(w t)"),
    "h_phase_deg": ("deg", "realised sway: first-harmonic phase against cos(w t)"),
    "theta_amplitude_deg": ("deg", "realised yaw: first-harmonic amplitude"),
    "theta_phase_deg": ("deg", "realised yaw: first-harmonic phase against cos(w t)"),
}
"""``realised.*`` of a run with free joints (:mod:`caudal.simulation.free`)."""
_FREE_JOINT = {
    "actuator_power": ("W/m", "mean power the actuator delivers through the series spring"),
    "actuator_work_per_cycle": ("J/m", "actuator work per cycle through the series spring"),
    "actuator_positive_work_per_cycle": ("J/m", "positive actuator work per cycle (no "
                                         "regeneration) through the series spring"),
    "series_load_amplitude": ("", "first-harmonic amplitude of the series spring's load"),
    "cycle_change": ("1", "change of the free coordinate from the last cycle but one to the "
                     "last, per amplitude"),
}
"""``free_joints.<joint>.*`` of a run with free joints ("" : the joint's load unit)."""

for _name, _text in CHECKS.items():  # summary.json "checks.x"; sweep tables "checks_x"
    register(f"checks.{_name}", "1", f"run check residual: {_text}")
for _sep in (".", "_"):  # the free joints' tables, dotted and flattened
    for _name, (_unit, _text) in _REALISED.items():
        register(f"realised{_sep}{_name}", _unit, _text)
    for _free, _load in (("sway", "N/m"), ("yaw", "N m/m")):
        for _name, (_unit, _text) in _FREE_JOINT.items():
            register(f"free_joints{_sep}{_free}{_sep}{_name}", _unit or _load,
                     f"free {_free} joint: {_text}")
    register(f"free_joints{_sep}newton_residual", "1", "free joints: largest converged "
             "residual of the joint equations per RMS fluid load")
    register(f"free_joints{_sep}energy_balance", "1", "free joints on a fin: the whole fin's "
             "energy-balance residual over the last cycle per the absolute work on its joints")
    register(f"free_joints{_sep}newton_iterations_max", "1", "free joints: most residual "
             "evaluations in one step")

for _joint in JOINTS:  # the entries whose unit depends on the joint
    _C = _COMPLIANCE[_joint]
    register(f"{_joint}.compliance_opt", _C, "optimum constant compliance C_op (may be < 0)",
             "Eq. 36", "C_op")
    register(f"{_joint}.compliance_constant", _C,
             "best constant compliance within the bounds (least positive actuator work)", "",
             "C")
    register(f"{_joint}.compliance_direct", _C,
             "compliance minimising the 2 omega actuator power oscillation (check of Eq. 36)",
             "Eq. 36", "C_direct")
    register(f"{_joint}.load", _LOAD[_joint], "actuator load over one cycle, interval mean",
             "Eqs. 20-21", "F_a" if _joint == "lateral" else "M_a")
    register(f"{_joint}.displacement", _DISPLACEMENT[_joint], "joint displacement", "", "x")
    register(f"{_joint}.scheme.compliance", _C, "spring compliance over one cycle, d / F",
             "Eqs. 18-19", "C")
    register(f"{_joint}.scheme.rms_load", _LOAD[_joint],
             "root mean square of the actuator load over the cycle", "", "F_rms")
    _K = _STIFFNESS[_joint]
    register(f"{_joint}.scheme.stiffness", _K,
             "constant parallel stiffness from the body to the foil", "", "k")
    register(f"{_joint}.stiffness_opt", _K,
             "constant parallel stiffness with the least positive work, unbounded", "", "k_opt")
    register(f"{_joint}.stiffness_rms", _K,
             "constant parallel stiffness with the least mean squared load, unbounded", "",
             "k_rms")
    register(f"{_joint}.electrical.stiffness", _K,
             "constant parallel stiffness chosen for the battery", "", "k")
    register(f"{_joint}.electrical.compliance", _C,
             "constant series compliance chosen for the battery", "", "C")
    register(f"{_joint}.electrical.gear_ratio", _GEAR[_joint],
             "gear ratio, motor angle per joint angle (per metre of sway)", "", "n")
    register(f"{_joint}.best.gear_ratio", _GEAR[_joint], "gear ratio of the best scheme", "",
             "n")


# --------------------------------------------------------------------------------------------
# a fin with a span: the run's own loads are the whole fin's (caudal.quantities.lookup.PER_SPAN)
# --------------------------------------------------------------------------------------------

for _name, _unit, _text in (
        ("aspect_ratio", "1", "aspect ratio of the fin, span^2 / planform area"),
        ("planform_area", "m^2", "planform area of the fin S (C_T and C_P are on it)"),
        ("thrust_per_span", "N/m", "mean thrust of the fin per metre of span"),
        ("power_per_span", "W/m", "mean power of the fin per metre of span"),
        ("span.span", "m", "fin span b, tip to tip"),
        ("span.stations", "1", "lifting-line strips per half span"),
        ("span.planform", "", "planform of the fin"),
        ("span.model", "", "finite-span model (physics.finite_span)"),
        ("span_circulation", "m^2/s", "bound circulation of each lifting-line strip"),
        ("span_onset", "m/s", "3-D correction velocity (lateral) at each lifting-line strip"),
        ("span_X", "N/m", "force along +X on each lifting-line strip per unit span"),
        ("span_Y", "N/m", "lateral force on each lifting-line strip per unit span"),
        ("span_M", "N m/m", "moment about the pivot axis on each lifting-line strip per unit span"),
        ("station_z", "m", "span position of the lifting-line strips from mid-span"),
        ("station_chord", "m", "local chord of the lifting-line strips")):
    register(_name, _unit, _text)


# --------------------------------------------------------------------------------------------
# the robot: body drag, battery, self-propulsion (caudal.simulation.robot)
# --------------------------------------------------------------------------------------------

for _name, _unit, _text in (
        ("speed", "m/s", "forward speed of the run (the self-propelled speed when searched)"),
        ("body_drag", "N", "drag of the robot's body at the forward speed"),
        ("battery.power", "W", "battery power: both joints at their recommended drive, plus "
         "the hotel power"),
        ("battery.sway_power", "W", "battery power of the sway joint at its recommended drive"),
        ("battery.yaw_power", "W", "battery power of the yaw joint at its recommended drive"),
        ("battery.hotel_power", "W", "electrical power drawn whatever the fin does"),
        ("battery.energy_per_metre", "J/m", "battery energy per metre travelled, power / speed"),
        ("battery.cost_of_transport", "1", "cost of transport, power / (mass g speed)"),
        ("battery.range", "km", "distance on a full battery, capacity / power x speed"),
        ("battery.endurance", "h", "time on a full battery, capacity / power"),
        ("battery.thrust_per_power", "N/W", "the whole fin's mean thrust per battery power"),
        ("self_propulsion.speed", "m/s", "self-propelled speed: mean thrust = body drag"),
        ("self_propulsion.thrust", "N", "the fin's mean thrust at the self-propelled speed"),
        ("self_propulsion.drag", "N", "the body's drag at the self-propelled speed"),
        ("self_propulsion.residual", "1", "(thrust - drag) / drag at the self-propelled speed"),
        ("self_propulsion.runs", "1", "runs the self-propulsion search took"),
        ("self_propulsion.bracket_low", "m/s", "slower end of the bracket of the search"),
        ("self_propulsion.bracket_high", "m/s", "faster end of the bracket of the search")):
    register(_name, _unit, _text)


# the free-swimming robot (caudal.simulation.free_swim): its table and the body's time series
for _name, _unit, _text in (
        ("free_swimming.mean_speed", "m/s", "free body's mean forward speed over the last cycle"),
        ("free_swimming.surge_amplitude", "m/s", "half the peak-to-peak forward speed of the "
         "free body over the last cycle"),
        ("free_swimming.sway_recoil", "m", "first-harmonic amplitude of the free body's sway "
         "at its centre of mass (from its mean path)"),
        ("free_swimming.yaw_recoil", "deg", "first-harmonic amplitude of the free body's yaw"),
        ("free_swimming.fin_sway_amplitude", "m", "first-harmonic amplitude of the fin's pivot "
         "sway in the water's frame (from the mean path)"),
        ("free_swimming.fin_yaw_amplitude", "deg", "first-harmonic amplitude of the fin's angle "
         "in the water's frame"),
        ("free_swimming.mean_heading", "deg", "free body's mean heading over the last cycle"),
        ("free_swimming.lateral_drift", "m/s", "free body's drift across its mean path"),
        ("free_swimming.clamped_speed", "m/s", "clamped self-propelled speed (the first guess)"),
        ("free_swimming.power", "W", "battery power with recoil: both joints at their "
         "recommended drive, plus the hotel power"),
        ("free_swimming.clamped_power", "W", "battery power of the clamped body at the free "
         "mean speed"),
        ("free_swimming.energy_per_metre", "J/m", "battery energy per metre travelled with "
         "recoil, power / mean speed"),
        ("free_swimming.cost_of_transport", "1", "cost of transport with recoil, power / (mass "
         "g mean speed)"),
        ("free_swimming.range", "km", "distance on a full battery with recoil, capacity / power "
         "x mean speed"),
        ("free_swimming.endurance", "h", "time on a full battery with recoil, capacity / "
         "power"),
        ("free_swimming.joint_power", "W", "mean mechanical power the joints deliver to the "
         "fin with recoil"),
        ("free_swimming.clamped_joint_power", "W", "mean power the clamped fin delivers to the "
         "water at the free mean speed"),
        ("free_swimming.sway_force_amplitude", "N", "first-harmonic amplitude of the sway "
         "joint's force on the fin with recoil"),
        ("free_swimming.yaw_moment_amplitude", "N m", "first-harmonic amplitude of the yaw "
         "joint's moment on the fin with recoil"),
        ("free_swimming.cycles", "1", "cycles of the free march"),
        ("free_swimming.wall_seconds", "s", "wall time of the free march"),
        ("free_swimming.surge_time_constant", "s", "body's mass with its added and the fin's "
         "over the drag's slope at the clamped speed"),
        ("free_swimming.added_sway", "kg", "body's sway added mass (given or slender-body)"),
        ("free_swimming.added_yaw", "kg m^2", "body's yaw added inertia (given or "
         "slender-body)"),
        ("body_x", "m", "free body's centre of mass, forward from its start"),
        ("body_y", "m", "free body's centre of mass, sideways from its start"),
        ("body_heading", "rad", "free body's heading"),
        ("body_yaw_rate", "rad/s", "free body's yaw rate"),
        ("body_surge", "m/s", "free body's forward speed in its own axes"),
        ("body_sway", "m/s", "free body's lateral speed in its own axes"),
        ("fin_angle_free", "rad", "fin's angle in the water's frame with recoil")):
    register(_name, _unit, _text)


register("whole_fin", "1", "1 if the run's loads, powers and energies are the whole fin's "
         "(a case with foil.span), 0 if per metre of span (a 2-D section)")
