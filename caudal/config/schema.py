"""The case file's keys: every section, key, type, default, allowed range, unit and meaning.

Declared once, in :data:`SCHEMA`; the parser (:mod:`caudal.config.parse`), the ``--set``
overrides (:mod:`caudal.config.overrides`) and ``docs/case-file.md`` (:mod:`caudal.pages.schema`)
are driven by it, so they cannot disagree. Its defaults reproduce the founding paper's foil and
motion (:mod:`caudal.config.paper`) and are the one set of numerics defaults: validation, the
study and the benchmarks read them from here.

Some keys form *exclusive groups* (:data:`GROUPS`, e.g. ``st_te`` | ``st`` | ``frequency``): at
most one key of a group may be given; giving one suppresses the group's default key. A key that
does not apply to the chosen ``motion.kind`` (e.g. ``h_star`` under ``kind = "impulsive"``) is an
error.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from caudal.config.keys import (
    ANGLE,
    ANY,
    BOOL,
    KINDS,
    NON_NEGATIVE,
    POSITIVE,
    Check,
    Key,
    choice,
    interval,
)
from caudal.flow.planform import CONTROL_POINTS, PLANFORMS

__all__ = ["SCHEMA", "GROUPS", "Group", "KINDS", "NACA_MAX_THICKNESS", "NACA_MAX_CHORD",
           "MIN_STEPS_PER_CYCLE", "group_of", "default"]

SPAN_MODELS = ("lifting_line", "strip", "vortex_lattice")
"""Values of ``physics.finite_span``."""
NACA_MAX_THICKNESS = 0.2
"""Largest foil.thickness with profile = "naca" (caudal.flow.naca.MAX_THICKNESS)."""
NACA_MAX_CHORD = 1e4
"""Largest foil.chord [m] with profile = "naca": the fitted map's 64 Laurent coefficients are
scaled by chord^(n+1), which exceeds the largest float beyond about 5e4 m (a chord of 1e6 m
ended in a non-finite flow at the first step)."""
MIN_STEPS_PER_CYCLE = 20
"""Fewest time steps per motion cycle accepted, whether given directly or through a time step."""


@dataclass(frozen=True)
class Group:
    """Keys of one section of which at most one may be given.

    When none is given, the member that applies to the motion kind and has a default is used.
    """

    section: str
    keys: tuple[str, ...]

    def default_key(self, kind: str) -> str:
        for name in self.keys:
            key = SCHEMA[self.section][name]
            if kind in key.kinds and key.default is not None:
                return name
        raise AssertionError(f"group {self.keys} has no default for kind {kind!r}")


_H = ("harmonic",)


_I = ("impulsive",)


SCHEMA: dict[str, dict[str, Key]] = {
    "fluid": {
        "density": Key(float, 1000.0, POSITIVE, "kg/m^3", "Fluid density rho."),
        "speed": Key(float, 0.4, POSITIVE, "m/s", "Forward speed U of the foil (fluid at rest)."),
        "viscosity": Key(
            float,
            1.0e-6,
            interval(1e-8, 1e-2),
            "m^2/s",
            "Kinematic viscosity nu (water at 20 C); used only by physics.viscous_drag. "
            "From 1e-8 (far below any liquid's) to 1e-2 (a heavy oil).",
            scaled=False,
        ),
    },
    "foil": {
        "chord": Key(float, 0.1, POSITIVE, "m", "Chord length c."),
        "thickness": Key(
            float,
            0.12,
            Check(lambda v: v == 0 or 1e-6 <= v < 0.5, "in [0, 0.5), 0 or >= 1e-06"),
            "-",
            "Maximum thickness / chord of the symmetric section (0 = flat plate); at most 0.2 "
            'with profile = "naca". A non-zero thickness below 1e-6 is refused: the map\'s '
            "parameters cannot be solved for it (and it is a flat plate to the method).",
        ),
        "pivot": Key(
            float,
            1.0 / 3.0,
            interval(0, 1),
            "-",
            "Pivot position b* = b/c, distance of the pivot behind the leading edge / chord.",
            shown="1/3",
        ),
        "mass": Key(float, 0.8221, NON_NEGATIVE, "kg/m", "Foil mass m per unit span."),
        "inertia": Key(
            float,
            0.000537,
            NON_NEGATIVE,
            "kg m^2/m",
            "Moment of inertia I_zz of the foil about the pivot, per unit span.",
        ),
        "x_cg": Key(
            float,
            0.0,
            ANY,
            "m",
            "Centre of mass x_G along the body axis, measured from the pivot, positive forward "
            "(with span: the whole fin's).",
        ),
        "profile": Key(
            str,
            "joukowski",
            choice("joukowski", "naca"),
            "-",
            "Section shape: a symmetric Joukowski profile, or the NACA 00tt section (closed "
            "trailing edge) by a fitted conformal map (caudal/flow/naca.py; chord at most "
            "1e4 m, its series overflows beyond).",
        ),
        "span": Key(
            float,
            None,
            POSITIVE,
            "m",
            "Fin span b, tip to tip (two free tips, symmetric about mid-span). Given: loads, "
            "powers, energies and the joints' designs are the whole fin's, with "
            "physics.finite_span; chord is then the root chord, and the fin's mass and inertia "
            "are fin_mass and fin_inertia, or mass and inertia per metre of span times the span "
            "(uniform). Absent: 2-D, per metre of span, no tip losses.",
        ),
        "planform": Key(
            str,
            "rectangular",
            choice(*PLANFORMS),
            "-",
            "Chord along the span (with span): constant, elliptic, or tapered linearly from the "
            "root chord to taper x root chord at the tips; the pivot lies on a straight axis at "
            "the same fraction pivot of every local chord.",
        ),
        "taper": Key(
            float,
            None,
            interval(0, 1, lo_open=True),
            "-",
            'Tip chord / root chord of planform = "tapered" (required there, refused otherwise).',
        ),
        "fin_mass": Key(
            float,
            None,
            NON_NEGATIVE,
            "kg",
            "The whole fin's mass (with span, instead of mass; give fin_inertia with it; "
            "docs/case-file.md, \"A fin's mass and inertia\").",
        ),
        "fin_inertia": Key(
            float,
            None,
            NON_NEGATIVE,
            "kg m^2",
            "The whole fin's moment of inertia about the pivot axis (with span, instead of "
            "inertia; give fin_mass with it).",
        ),
    },
    "motion": {
        "kind": Key(
            str,
            "harmonic",
            choice(*KINDS),
            "-",
            "Harmonic sway and yaw (Eqs. 1-2), or an impulsive start at a constant angle.",
        ),
        "h_star": Key(float, 0.75, NON_NEGATIVE, "-", "Sway amplitude / chord, h* = h0/c.", _H),
        "h0": Key(float, None, NON_NEGATIVE, "m", "Sway amplitude h0.", _H),
        "alpha0_deg": Key(
            float,
            15.0,
            ANGLE,
            "deg",
            "Nominal angle of attack alpha0; the yaw amplitude follows from Eq. (41).",
            _H,
        ),
        "theta0_deg": Key(float, None, ANGLE, "deg", "Yaw amplitude theta0.", _H),
        "st_te": Key(
            float,
            0.30,
            POSITIVE,
            "-",
            "Strouhal number on the trailing-edge excursion, St_TE = f A_TE / U (Eq. 9).",
            _H,
        ),
        "st": Key(float, None, POSITIVE, "-", "Strouhal number St = f 2 h0 / U (Eq. 8).", _H),
        "frequency": Key(float, None, POSITIVE, "Hz", "Motion frequency f.", _H),
        "phase_deg": Key(
            float,
            90.0,
            ANY,
            "deg",
            "Phase phi by which yaw leads sway, theta = theta0 cos(w t + phi) (Eq. 2).",
            _H,
        ),
        "alpha_deg": Key(
            float, 5.0, ANGLE, "deg", "Constant angle of attack after the impulsive start.", _I
        ),
    },
    "numerics": {
        "cycles": Key(int, 6, interval(1), "-", "Number of motion cycles simulated.", _H),
        "chords": Key(
            float, 20.0, POSITIVE, "-", "Distance travelled, in chords (impulsive start).", _I
        ),
        "duration": Key(float, None, POSITIVE, "s", "Simulated time."),
        "steps_per_cycle": Key(
            int, 256, interval(MIN_STEPS_PER_CYCLE), "-", "Time steps per motion cycle.", _H
        ),
        "steps_per_chord": Key(
            int, 40, interval(4), "-", "Time steps per chord travelled (impulsive start).", _I
        ),
        "time_step": Key(
            float,
            None,
            POSITIVE,
            "s",
            f"Time step; for harmonic motion at least {MIN_STEPS_PER_CYCLE} steps per cycle.",
        ),
        "average_cycles": Key(
            int,
            2,
            interval(1),
            "-",
            "Whole final cycles over which metrics are averaged; at most cycles - 1.",
            _H,
        ),
        "core_radius": Key(
            float,
            0.02,
            interval(1e-4, 0.2),
            "-",
            "Vortex-blob core radius / chord (desingularised kernel). Limited to [1e-4, 0.2]: "
            "below, the sums approach point vortices, whose close encounters are singular (with "
            "a release fraction of 1e-12 a core of 1e-12 gave C_P 113 instead of 0.57); above, "
            "the smeared wake shifts C_T by more than 1 % (+6 % at 0.49).",
        ),
        "release_fraction": Key(
            float,
            0.3,
            interval(0.1, 1),
            "-",
            "Each new wake vortex is released this fraction of (speed at which fluid leaves the "
            "trailing edge x time step) behind the edge, along the cusp (see docs/theory.md). "
            "Limited to [0.1, 1], where C_T stays within 17 % of its value at 0.3 (default case): "
            "nearer the cusp, where the mapped velocity is singular, the new vortices are flung "
            "away (C_T 0.18 at 0.01, 0.09 at 1e-6, against 0.44).",
        ),
        "wake_merge": Key(bool, True, BOOL, "-", "Merge old far-wake vortices to save time."),
        "wake_method": Key(
            str,
            "auto",
            choice("auto", "direct", "tree"),
            "-",
            "How the wake's mutual velocities are summed: direct pair sums, the tree code, or "
            "auto (direct below 2000 vortices, the tree above; docs/performance.md).",
        ),
        "threads": Key(
            int,
            1,
            interval(1, 256),
            "-",
            "Threads of the direct wake sum (used from 1000 vortices). A sweep's pool already "
            "fills the cores with one case per worker.",
        ),
        "periodic_tolerance": Key(
            float,
            1e-3,
            interval(0.0, 0.05),
            "-",
            "Stop a harmonic run at the end of the first cycle (after average_cycles + 1, at "
            "least 3) whose mean thrust and power differ from the previous cycle's by at most "
            "this fraction of the power (the thrust against power / speed); numerics.cycles is "
            "then the most that are run. 0 always runs numerics.cycles. The default keeps C_T "
            "and C_P within 0.2 % of a run of 6 cycles (docs/theory.md, section 3). Free "
            "[joints] always run numerics.cycles.",
            _H,
        ),
        "span_stations": Key(
            int,
            4,
            interval(1, 32),
            "-",
            "Strips per half span of the lifting-line model (physics.finite_span); 4 keeps the "
            "mean thrust and power within 1 % of 8 (docs/validation.md, section 8).",
        ),
        "chordwise_panels": Key(
            int,
            12,
            interval(1, 40),
            "-",
            'Vortex rings along the chord of the vortex lattice (physics.finite_span = '
            '"vortex_lattice"; uniform spacing).',
        ),
        "spanwise_panels": Key(
            int,
            12,
            interval(2, 200),
            "-",
            'Vortex rings across the span of the vortex lattice (physics.finite_span = '
            '"vortex_lattice"; cosine spacing, fine at both tips).',
        ),
        "lattice_ring_length": Key(
            float,
            0.125,
            interval(0.01, 0.5),
            "-",
            'Length of the wake ring the vortex lattice sheds each step over the mean chord, '
            'U dt / c: the lattice\'s time step (physics.finite_span = "vortex_lattice"; at '
            'least 32 steps per cycle). 0.125 is within 1 % of the time-step limit '
            '(docs/theory.md, section 11); a smaller one for a free joint whose energy balance '
            'fails.',
        ),
    },
    "physics": {
        "viscous_drag": Key(
            bool,
            False,
            BOOL,
            "-",
            "Add the section's quasi-steady profile drag at the instantaneous Reynolds number "
            "(fluid.viscosity) along the foil's motion; it lowers the thrust and its power is "
            "charged to the drives (caudal/flow/drag.py; a note when U c / nu lies outside the "
            "friction law's 1e3 ... 1e9). Off: inviscid flow.",
        ),
        "leading_edge_shedding": Key(
            bool,
            False,
            BOOL,
            "-",
            "Release vortices off the rounded leading edge while the magnitude of its suction "
            "parameter (LESP) exceeds 0.11, holding it there (Ramesh et al. 2014; "
            "caudal/flow/leading_edge.py, docs/theory.md section 9). Prescribed motion only. "
            "Off: the trailing edge alone sheds.",
        ),
        "finite_span": Key(
            str,
            None,
            choice(*SPAN_MODELS),
            "-",
            'How the tips are modelled (needs foil.span; default with a span: "lifting_line"): '
            "unsteady lifting-line theory with caudal's 2-D solution as strips "
            '(caudal/flow/lifting_line.py, docs/theory.md section 10), or "strip": the 2-D '
            "section times the span, no tip losses (for comparison), or \"vortex_lattice\": "
            "a thin fin's unsteady vortex lattice with a wake left where it is shed "
            "(caudal/flow/lattice/, docs/theory.md section 11).",
            shown='"lifting_line" with foil.span',
        ),
        "span_control": Key(
            str,
            "line",
            choice(*CONTROL_POINTS),
            "-",
            'Where the lifting line takes its 3-D correction (with physics.finite_span = '
            '"lifting_line"): "line", on a line through the trailing edges (the asymptotic '
            'theory: Prandtl\'s lifting line in steady flow), or "three_quarter", at three '
            "quarters of each chord behind a line through the quarter chords (Weissinger's rule: "
            "nearer 3-D panels in steady flow at low aspect ratio, docs/validation.md section 8).",
        ),
    },
}
"""section -> key -> :class:`Key`. The single source of truth for the case file."""


GROUPS: tuple[Group, ...] = (
    Group("motion", ("h_star", "h0")),
    Group("motion", ("alpha0_deg", "theta0_deg")),
    Group("motion", ("st_te", "st", "frequency")),
    Group("numerics", ("cycles", "chords", "duration")),
    Group("numerics", ("steps_per_cycle", "steps_per_chord", "time_step")),
    Group("foil", ("mass", "fin_mass")),
    Group("foil", ("inertia", "fin_inertia")),
)
"""Exclusive groups: at most one key of each may be given."""


def group_of(section: str, name: str) -> Group | None:
    for group in GROUPS:
        if group.section == section and name in group.keys:
            return group
    return None


def default(dotted: str) -> Any:
    """The schema default of ``section.key`` (e.g. ``numerics.core_radius``)."""
    section, _, name = dotted.partition(".")
    return SCHEMA[section][name].default
