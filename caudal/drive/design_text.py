"""A joint's spring and drive design as text: the table that ``caudal spring`` prints.

:func:`format_design` renders a :class:`~caudal.drive.joint_design.JointDesign` for the command
line: every scheme's mechanical energies and, with a motor, its battery energy.
"""

from __future__ import annotations

import numpy as np

from caudal.drive.energy import SchemeEnergy
from caudal.drive.joint_design import JointDesign
from caudal.drive.motor.battery import exceeded_text
from caudal.drive.motor.gearbox import GEAR_RATIO_LIMITS
from caudal.drive.schemes import SCHEMES, saving_text

__all__ = ["format_design"]


_saving = saving_text


def _spring_text(design: JointDesign, name: str) -> str:
    """The spring parameter of a scheme as shown in the table."""
    if name == "rigid":
        return "-"
    if name == "constant":
        return f"C={design.compliance_constant:.4g}"
    if name == "parallel":
        return f"k={design.springs.stiffness_constant:.4g}"
    if name == "series_parallel":
        sp = design.springs.series_parallel
        return f"k={sp.stiffness:.3g},C={sp.compliance:.3g}"
    return "schedule"


def _scheme_row(name: str, spring: str, s: SchemeEnergy) -> str:
    return (
        f"  {name:<25} {spring:>22} {s.positive_work:>10.4g} {s.negative_work:>10.4g} "
        f"{s.net_work:>10.4g} {s.tuning_work:>10.4g} {s.rms_load:>10.4g}  "
        f"{_saving(s.saved_fraction)}"
    )


def _header(design: JointDesign) -> list[str]:
    u = design.units
    status = "feasible" if design.feasible else "INFEASIBLE (outside the compliance bounds)"
    k_status = "feasible" if design.springs.feasible else "INFEASIBLE (outside the bounds)"
    law = design.law
    closed = ("" if law.periodic else
              " (its schedule did not close over one cycle: the drift was removed)")
    sp = design.springs
    return [
        f"{design.dof} joint: period {design.period:.6g} s, {design.cycles} cycle(s) averaged, "
        f"{design.time.size - 1} points per cycle",
        f"  optimum constant compliance (Eq. 36): {design.compliance_opt:.6g} {u['c']}  [{status}]",
        f"  check, full-signal minimum of P3:     {design.compliance_direct:.6g} {u['c']}",
        f"  best constant spring within bounds:   {design.compliance_constant:.6g} {u['c']}",
        f"  parallel stiffness, least positive work: {sp.stiffness_opt:.6g} {u['k']}  "
        f"[{k_status}]; least mean squared load: {sp.stiffness_rms:.6g}",
        f"  load higher-harmonic share: {design.load_harmonics.higher_harmonic_share:.4g}; "
        f"savable fraction of the rigid drive (Fig. 4): {100 * design.savable_fraction:.2f} %",
        f"  paper's law (Eqs. 37-40): at lower bound {100 * law.fraction_lower:.1f} % of the "
        f"cycle, at upper bound {100 * law.fraction_upper:.1f} %,",
        f"    asks for negative compliance {100 * law.fraction_negative:.1f} %{closed}",
    ]


def _motor_line(design: JointDesign) -> str:
    m = design.motor
    assert m is not None
    ratio = "optimal" if m.gear_ratio is None else f"{m.gear_ratio:.4g} {design.units['n']}"
    carried = ("the whole fin's load" if design.whole_fin else
               f"{m.span:.4g} m of span times the per-metre load")
    return (f"  motor: K_t {m.torque_constant:.4g} N m/A, R {m.resistance:.4g} ohm, span "
            f"{m.span:.4g} m (the joint carries {carried}), gear ratio {ratio}, gear "
            f"efficiency {m.gear_efficiency:.3g}")


def _electrical_lines(design: JointDesign) -> list[str]:
    if design.electrical is None or design.motor is None:
        return []
    u = design.units
    per_metre = any(np.isfinite(d.energy.energy_per_metre) for d in design.electrical.values())
    lines = ["", _motor_line(design),
             f"  {'battery, per cycle':<25} {'energy J':>10} {'power W':>9} {'mech. J':>10} "
             f"{'copper J':>10} {'friction J':>10} {'gear J':>10} {'braking J':>10} "
             f"{'ratio ' + u['n']:>12} {'rms N m':>9} {'peak rad/s':>10}"
             + (f" {'J/m trav.':>10}" if per_metre else "") + "  saving"]
    for name in SCHEMES:
        d = design.electrical[name]
        e = d.energy
        ratio = f"{e.gear_ratio:.4g}{'*' if d.gear_ratio_at_bound else ''}"
        lines.append(
            f"  {name:<25} {e.energy:>10.4g} {e.energy / design.period:>9.4g} "
            f"{e.mechanical:>10.4g} {e.copper_loss:>10.4g} {e.friction_loss:>10.4g} "
            f"{e.gear_loss:>10.4g} {e.braking_loss:>10.4g} {ratio:>12} {e.rms_torque:>9.3g} "
            f"{e.peak_speed:>10.4g}" + (f" {e.energy_per_metre:>10.4g}" if per_metre else "")
            + f"  {_saving(e.saved_fraction)}")
    lines.append(f"  energies per cycle of {design.period:.6g} s for the whole span; power = "
                 "energy / period; mech. = the actuator's net work on the joint")
    for name in SCHEMES:
        text = exceeded_text(design.electrical[name].energy, design.motor)
        if text:
            lines.append(f"  {name}: {text}")
    if any(d.gear_ratio_at_bound for d in design.electrical.values()):
        lo, hi = GEAR_RATIO_LIMITS
        lines.append(f"  * gear ratio at a limit of the search ({lo:g} ... {hi:g}): nothing in "
                     "the motor model bounds it (give rotor_inertia, friction or a gear_ratio)")
    return lines


def _best_line(design: JointDesign) -> str:
    best = design.best
    if best.basis == "battery":
        return f"  best drive: {best}"
    return f"  best drive (mechanical cost, no motor given): {best}"


def format_design(design: JointDesign) -> str:
    """Human-readable multi-line summary of a :class:`JointDesign` for the command line.

    Parameters
    ----------
    design : JointDesign

    Returns
    -------
    str
        Text without a trailing newline.

    Examples
    --------
    The table that ``caudal spring`` prints::

        import numpy as np
        from caudal.drive import design_joint, format_design

        t = np.linspace(0.0, 1.0, 129)
        x = 0.075 * np.cos(2 * np.pi * t)                        # sway [m]
        text = format_design(design_joint(t, x, 60.0 * x + np.sin(2 * np.pi * t)))
        assert text.startswith("lateral joint: period 1 s")
    """
    u = design.units
    lines = _header(design) + [
        "",
        f"  {'scheme':<25} {'spring':>22} {'positive':>10} {'negative':>10} {'net':>10} "
        f"{'tuning':>10} {'rms load':>10}  saving",
    ]
    for name in SCHEMES:
        lines.append(_scheme_row(name, _spring_text(design, name), design.scheme(name)))
    lines += [
        f"  work in {u['w']} per cycle, load in {u['f']}, C in {u['c']}, k in {u['k']}"
        f"{' (the whole fin)' if design.whole_fin else ''}; tuning cost: {design.tuning_cost}",
        "  saving = 1 - cost / rigid cost, cost = positive actuator work (+ positive tuning "
        "work when charged):",
        "  what a drive that cannot regenerate saves; 'savable' (Fig. 4) is the most any "
        "spring could save a drive",
        "  that pays for negative work as for positive work.",
    ]
    lines += _electrical_lines(design)
    lines.append(_best_line(design))
    if design.tuning_cost == "free":
        lines.append(
            f"  note: tuning is not charged, and the optimal schedule lets the tuning mechanism "
            f"supply {design.optimal.tuning_work:.4g} {u['w']};\n"
            "  charge it (tuning_cost='stored_energy') for a physical yardstick"
        )
    return "\n".join(lines)
