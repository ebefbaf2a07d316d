#!/usr/bin/env python3
"""3-D unsteady vortex-lattice reference numbers for caudal's finite-span model.

WHAT THIS NEEDS
    pterasoftware==5.1.0 (plus the numpy/scipy/numba it pulls in), installed in a
    SEPARATE virtual environment, e.g.

        python3 -m venv ptera-venv
        ptera-venv/bin/pip install pterasoftware==5.1.0

    This script is a stand-alone validation helper.  It is NOT imported by caudal
    and PteraSoftware is NOT a runtime (or test) dependency of caudal.

WHAT IT DOES
    Rigid rectangular fin (chord c, span b = AR * c, both tips free, no symmetry
    plane), advancing at U in still water, swaying (heaving) h(t) = h0 cos(w t)
    and yawing (pitching) theta(t) = theta0 cos(w t + phi), phi = +90 deg, about a
    spanwise axis through the pivot at c/3 behind the leading edge.  The founding
    paper's motion ("paper") and a pure-heave case ("heave", theta0 = 0).

    For each run it writes one CSV row with the cycle-averaged thrust and power
    coefficients, the efficiency, the first-harmonic amplitude of the lateral
    force coefficient, a periodicity measure and the wall time, and a second CSV
    with C_T(AR)/C_T(AR_ref) and C_P(AR)/C_P(AR_ref) for runs that share
    everything but the aspect ratio.

FRAMES (mapping between caudal's 2-D plane and PteraSoftware's geometry axes G)
    PteraSoftware G axes: +x aft (leading edge -> trailing edge), +y spanwise
    (right), +z up; with alpha = beta = 0 the free stream is +x in G.
    caudal: X forward (direction of travel), Y lateral (left), theta CCW from +X.
    Mapping used here:  X_caudal = -x_G,  Y_caudal = +z_G,  Z_caudal = +y_G.
    Hence the sway is the z_G ("heave") oscillation of the wing's leading-edge
    root point, and caudal's theta is a positive rotation about +y_G, which is
    what PteraSoftware's WingMovement angle angles_Gs_to_Wn_ixyz[1] produces
    (checked numerically from the generated panel geometry in check_kinematics).
    PteraSoftware oscillations are a*sin(w t + phase):
        h0 cos(w t)             -> phaseLer z   = +90 deg
        theta0 cos(w t + 90deg) -> phaseAngle y = 180 deg  (= -theta0 sin(w t))
    check_kinematics() recomputes the angle of attack at the pivot from the
    generated geometry and refuses to run unless its maximum is
    atan(w h0 / U) - theta0 (15 deg), i.e. the yaw feathers.

LOADS AND POWER
    PteraSoftware gives, per panel and per time step, the force (G axes) and the
    moment about the airplane's CG (the G origin, which never moves).  From them:
      thrust     T(t) = -sum F_x                      (forward = -x_G)
      lateral    Y(t) =  sum F_z                      (caudal's F_y)
      moment about the moving pivot  M_P = M_CG - r_P x F
      power to the fluid, route "moment":
                 P = -(F . v_P + M_P . omega) = -(F_z hdot + M_P,y thetadot)
      power to the fluid, route "panel":
                 P = -sum_i F_i . v_i,  v_i = v_P + omega x (r_i - r_P)
                 with r_i the panel collocation point (PteraSoftware applies its
                 leg forces at the leg centres, so the two routes differ by the
                 intra-panel moment arm only).
      hdot, thetadot, r_P and v_P are the exact (analytic) kinematics at the
      sample time t_n = n dt.
    Coefficients: C_T = mean(T)/(q S), C_P = mean(P)/(q U S), C_Y = Y/(q S),
    q = 0.5 rho U^2, S = b c.  Means are over the last whole cycle (the last
    steps_per_cycle samples, a rectangle rule that is exact for a periodic
    band-limited signal); "periodicity" compares it with the cycle before.

USAGE
    venv/bin/python pterasoftware_reference.py                      # default set
    venv/bin/python pterasoftware_reference.py --ar 2 4 8 32 --steps 40 80 160 \
        --cases paper heave --nc 6 --ns-per-ar 2 --ns-min 8 --ns-max 32 --cycles 5
    venv/bin/python pterasoftware_reference.py --summarize          # tables only
    venv/bin/python pterasoftware_reference.py --one --ar 2 --steps 80 --cycles 3 \
        --cases paper --ns-min 20 --ns-max 20
        # one run, no CSV: a JSON line on stdout with C_T, C_P and the wall
        # seconds of the solver alone and of the whole case (build, kinematics
        # check, solve, post-process); --warm-up first runs 3 steps of the same
        # mesh so that numba's compilation is not timed.  Used by
        # lattice_vs_pterasoftware.py.
    Spanwise panels = clip(round(ns_per_ar * AR), ns_min, ns_max), cosine spaced.
    Rows are appended to --out (default pterasoftware_reference.csv) as each run
    finishes; the ratio CSV (--ratios-out) is rebuilt from the whole of --out at
    the end.  --histories DIR also writes each run's per-step C_T, C_Y, C_P.
    Cost grows like steps_per_cycle^2 * panels * spanwise panels; on 2 cores
    the 6x16-panel AR 8 run takes ~15 s at 40 steps/cycle, ~4-7 min at 160.
"""

from __future__ import annotations

import argparse
import csv
import datetime as _dt
import math
import os
import platform
import sys
import time

import numpy as np

import pterasoftware as ps

# ---------------------------------------------------------------------------
# The motion (SI units), as given by the caudal developers.
# ---------------------------------------------------------------------------
RHO = 1000.0  # water, kg/m^3
NU = 1.0e-6  # water kinematic viscosity (only enters PteraSoftware's core growth)
U = 0.4  # forward speed, m/s
CHORD = 0.1  # m
H0 = 0.075  # sway (heave) amplitude, m
THETA0 = 0.45642548693663504  # yaw (pitch) amplitude, rad (26.15 deg)
PHI_DEG = 90.0  # yaw leads sway by +90 deg (feathering)
FREQ = 0.7418166414487755  # Hz
PIVOT_FRACTION = 1.0 / 3.0  # pivot at c/3 behind the leading edge
OMEGA = 2.0 * math.pi * FREQ
PERIOD = 1.0 / FREQ

# Alternative motions selectable with --st-te (trailing-edge Strouhal number).
# Values copied from caudal's paper_case(St_TE).motion (sway amplitude and the
# 15 deg maximum angle of attack held fixed; phase +90 deg, yaw leading sway).
# St_TE = 0.3 is the default and uses the constants above unchanged.
MOTIONS_BY_ST_TE = {
    0.5: dict(H0=0.07500000000000001, THETA0=0.673073967612577,
              FREQ=1.1498193378219235, PHI_DEG=90.0),
}


def select_motion(st_te: float) -> str:
    """Sets the module motion constants for St_TE; returns the case-name suffix."""
    global H0, THETA0, FREQ, PHI_DEG, OMEGA, PERIOD
    if st_te == 0.3:
        return ""
    if st_te not in MOTIONS_BY_ST_TE:
        raise SystemExit(f"no motion tabulated for St_TE = {st_te}")
    m = MOTIONS_BY_ST_TE[st_te]
    H0, THETA0, FREQ, PHI_DEG = m["H0"], m["THETA0"], m["FREQ"], m["PHI_DEG"]
    OMEGA = 2.0 * math.pi * FREQ
    PERIOD = 1.0 / FREQ
    return f"_st{st_te:g}"

CSV_FIELDS = [
    "case",
    "aspect_ratio",
    "steps_per_cycle",
    "chordwise_panels",
    "spanwise_panels",
    "cycles",
    "averaged_cycles",
    "averaged_cycle_index",
    "C_T",
    "C_P",
    "efficiency",
    "CY1_amplitude",
    "periodicity",
    "wall_seconds",
    # extra columns (documented in README.md)
    "C_P_panel_route",
    "C_P_panel_route_quarter",
    "power_route_rel_diff",
    "C_T_prev_cycle",
    "C_P_prev_cycle",
    "periodicity_C_T",
    "periodicity_C_P",
    "CY1_phase_deg",
    "max_alpha_deg",
    "wake",
    "chordwise_spacing",
    "spanwise_spacing",
    "spanwise_rule",
    "max_wake_cycles",
    "pterasoftware_version",
]


def kinematics(t: np.ndarray | float, theta0: float):
    """Exact sway/yaw kinematics at time t, in PteraSoftware's G axes.

    Returns z (heave of the pivot), zdot, theta (rotation about +y_G, equal to
    caudal's theta), thetadot.
    """
    z = H0 * np.cos(OMEGA * t)
    zdot = -H0 * OMEGA * np.sin(OMEGA * t)
    theta = theta0 * np.cos(OMEGA * t + math.radians(PHI_DEG))
    thetadot = -theta0 * OMEGA * np.sin(OMEGA * t + math.radians(PHI_DEG))
    return z, zdot, theta, thetadot


def build_movement(
    aspect_ratio: float,
    theta0: float,
    steps_per_cycle: int,
    cycles: int,
    nc: int,
    ns: int,
    chordwise_spacing: str,
    spanwise_spacing: str,
    max_wake_cycles: int | None,
    num_steps: int | None = None,
):
    """Builds the PteraSoftware Movement for one run (num_steps: instead of
    cycles * steps_per_cycle + 1)."""
    span = aspect_ratio * CHORD
    # The camber line of NACA 0012 is straight, so the VLM sees a flat plate.
    airfoil = ps.geometry.airfoil.Airfoil(name="naca0012")
    root = ps.geometry.wing_cross_section.WingCrossSection(
        airfoil=airfoil,
        num_spanwise_panels=ns,
        chord=CHORD,
        spanwise_spacing=spanwise_spacing,
    )
    tip = ps.geometry.wing_cross_section.WingCrossSection(
        airfoil=airfoil,
        num_spanwise_panels=None,
        chord=CHORD,
        Lp_Wcsp_Lpp=(0.0, span, 0.0),
    )
    # One non-symmetric wing from y = 0 to y = b: both ends are free tips.
    wing = ps.geometry.wing.Wing(
        wing_cross_sections=[root, tip],
        name="fin",
        symmetric=False,
        num_chordwise_panels=nc,
        chordwise_spacing=chordwise_spacing,
    )
    airplane = ps.geometry.airplane.Airplane(
        wings=[wing], name=f"fin_AR{aspect_ratio:g}", s_ref=span * CHORD,
        c_ref=CHORD, b_ref=span,
    )

    wcs_movements = [
        ps.movements.wing_cross_section_movement.WingCrossSectionMovement(
            base_wing_cross_section=wcs
        )
        for wcs in wing.wing_cross_sections
    ]
    pitch_kwargs = {}
    if theta0 != 0.0:
        # theta0 cos(w t + 90 deg) = theta0 sin(w t + 180 deg)
        pitch_phase = ((PHI_DEG + 90.0 + 180.0) % 360.0) - 180.0
        if pitch_phase == -180.0:
            pitch_phase = 180.0
        pitch_kwargs = dict(
            ampAngles_Gs_to_Wn_ixyz=(0.0, math.degrees(theta0), 0.0),
            periodAngles_Gs_to_Wn_ixyz=(0.0, PERIOD, 0.0),
            phaseAngles_Gs_to_Wn_ixyz=(0.0, pitch_phase, 0.0),
        )
    wing_movement = ps.movements.wing_movement.WingMovement(
        base_wing=wing,
        wing_cross_section_movements=wcs_movements,
        # h0 cos(w t) = h0 sin(w t + 90 deg), on z_G (caudal's lateral Y).
        ampLer_Gs_Cgs=(0.0, 0.0, H0),
        periodLer_Gs_Cgs=(0.0, 0.0, PERIOD),
        phaseLer_Gs_Cgs=(0.0, 0.0, 90.0),
        # rotate about the point c/3 aft of the leading edge (on the root section;
        # the axis is spanwise, so this is the whole pivot line).
        rotationPointOffset_Gs_Ler=(PIVOT_FRACTION * CHORD, 0.0, 0.0),
        **pitch_kwargs,
    )
    airplane_movement = ps.movements.airplane_movement.AirplaneMovement(
        base_airplane=airplane, wing_movements=[wing_movement]
    )
    operating_point = ps.operating_point.OperatingPoint(
        rho=RHO, vCg__E=U, alpha=0.0, beta=0.0, nu=NU
    )
    op_movement = ps.movements.operating_point_movement.OperatingPointMovement(
        base_operating_point=operating_point
    )
    movement = ps.movements.movement.Movement(
        airplane_movements=[airplane_movement],
        operating_point_movement=op_movement,
        delta_time=PERIOD / steps_per_cycle,
        # t = 0 .. cycles*T inclusive
        num_steps=num_steps if num_steps else cycles * steps_per_cycle + 1,
        max_wake_cycles=max_wake_cycles,
    )
    return movement


def check_kinematics(movement, theta0: float, steps_per_cycle: int) -> float:
    """Checks the generated geometry against the intended motion.

    Reconstructs the pivot position and the chord angle from the panel corners
    of every step of the first cycle, compares them with kinematics(), and
    returns the maximum angle of attack at the pivot (deg).
    """
    dt = movement.delta_time
    alphas = []
    for step in range(steps_per_cycle + 1):
        wing = movement.airplanes[0][step].wings[0]
        panels = wing.panels
        le = np.asarray(panels[0, 0].Flpp_G_Cg, dtype=float)
        te = np.asarray(panels[-1, 0].Blpp_G_Cg, dtype=float)
        chord_vec = te - le
        pivot = le + PIVOT_FRACTION * chord_vec
        t = step * dt
        z, zdot, theta, _ = kinematics(t, theta0)
        # A rotation th about +y_G takes the chord direction (+1, 0, 0) (LE->TE) to
        # (cos th, 0, -sin th), so th = atan2(-dz, dx) of the LE->TE vector.  The
        # forward axis (TE->LE) is then (-cos th, 0, sin th) in G, i.e. (cos th,
        # sin th) in caudal's (X, Y) = (-x_G, z_G): th is caudal's theta.
        theta_geom = math.atan2(-chord_vec[2], chord_vec[0])
        if abs(theta_geom - theta) > 1e-9 or np.max(
            np.abs(pivot - np.array([PIVOT_FRACTION * CHORD, 0.0, z]))
        ) > 1e-9:
            raise RuntimeError(
                f"geometry does not follow the intended motion at step {step}: "
                f"theta_geom={theta_geom}, theta={theta}, pivot={pivot}, z={z}"
            )
        # Flow relative to the pivot (G axes): free stream +x, minus the pivot
        # velocity (0, 0, zdot).  Angle of attack = flow angle - chord angle,
        # both measured from +x_G toward +z_G.
        flow_angle = math.atan2(-zdot, U)
        chord_angle = math.atan2(chord_vec[2], chord_vec[0])
        alphas.append(flow_angle - chord_angle)
    max_alpha = math.degrees(max(abs(a) for a in alphas))
    # Nominal angle of attack (caudal's alpha0 definition, Eq. 41): 15 deg for
    # the paper motion at every St_TE.
    nominal = math.degrees(math.atan(OMEGA * H0 / U) - theta0)
    if theta0 != 0.0 and abs(nominal - 15.0) > 1e-6:
        raise RuntimeError(f"nominal angle of attack {nominal:.6f} deg, not 15 deg")
    # Realised maximum of |atan(A s) - theta0 s|, s = sin(w t), A = w h0 / U.  It
    # equals the nominal value when theta0 <= A / (1 + A^2) (St_TE 0.3); for
    # larger theta0 (St_TE 0.5) the peak moves off mid-stroke and exceeds it.
    amp = OMEGA * H0 / U
    s = np.linspace(-1.0, 1.0, 200001)
    expected = math.degrees(float(np.max(np.abs(np.arctan(amp * s) - theta0 * s))))
    if abs(max_alpha - expected) > 0.2:
        raise RuntimeError(
            f"realised max angle of attack {max_alpha:.3f} deg, expected "
            f"{expected:.3f} deg (nominal {nominal:.3f}): yaw phase/sign is wrong"
        )
    return max_alpha


def post_process(problem, theta0: float, steps_per_cycle: int, cycles: int):
    """Turns the per-panel loads into cycle-averaged coefficients."""
    dt = problem.delta_time
    n_steps = problem.num_steps
    q = 0.5 * RHO * U**2
    steady = problem.steady_problems
    area = None
    thrust = np.zeros(n_steps)
    lateral = np.zeros(n_steps)
    p_moment = np.zeros(n_steps)
    p_panel = np.zeros(n_steps)
    p_panel_bv = np.zeros(n_steps)
    for step in range(1, n_steps):
        airplane = steady[step].airplanes[0]
        wing = airplane.wings[0]
        panels = np.ravel(wing.panels)
        if area is None:
            area = airplane.s_ref
        forces = np.array([p.forces_GP1 for p in panels])
        moments = np.array([p.moments_GP1_CgP1 for p in panels])
        colloc = np.array([p.Cpp_GP1_CgP1 for p in panels])
        # centre of each panel's front (bound) leg: the panel's quarter point
        bvp = np.array(
            [0.5 * (np.asarray(p.Frbvp_GP1_CgP1) + np.asarray(p.Flbvp_GP1_CgP1))
             for p in panels]
        )
        t = step * dt
        z, zdot, _, thetadot = kinematics(t, theta0)
        r_p = np.array([PIVOT_FRACTION * CHORD, 0.0, z])
        v_p = np.array([0.0, 0.0, zdot])
        omega = np.array([0.0, thetadot, 0.0])
        f_tot = forces.sum(axis=0)
        m_cg = moments.sum(axis=0)
        m_p = m_cg - np.cross(r_p, f_tot)
        thrust[step] = -f_tot[0]
        lateral[step] = f_tot[2]
        p_moment[step] = -(f_tot @ v_p + m_p @ omega)
        v_i = v_p + np.cross(omega, colloc - r_p)
        p_panel[step] = -np.sum(forces * v_i)
        v_bv = v_p + np.cross(omega, bvp - r_p)
        p_panel_bv[step] = -np.sum(forces * v_bv)

    def cycle_mean(x, k):
        """Mean over cycle k counted from the end (k = 1 is the last cycle)."""
        hi = n_steps - (k - 1) * steps_per_cycle
        lo = hi - steps_per_cycle
        return float(np.mean(x[lo:hi]))

    ct = cycle_mean(thrust, 1) / (q * area)
    cp = cycle_mean(p_moment, 1) / (q * U * area)
    cp_panel = cycle_mean(p_panel, 1) / (q * U * area)
    cp_panel_bv = cycle_mean(p_panel_bv, 1) / (q * U * area)
    ct_prev = cycle_mean(thrust, 2) / (q * area)
    cp_prev = cycle_mean(p_moment, 2) / (q * U * area)
    # first harmonic of C_Y over the last cycle
    lo = n_steps - steps_per_cycle
    t_last = np.arange(lo, n_steps) * dt
    cy = lateral[lo:n_steps] / (q * area)
    c1 = 2.0 / steps_per_cycle * np.sum(cy * np.exp(-1j * OMEGA * t_last))
    per_ct = abs(ct - ct_prev) / max(abs(ct), 1e-12)
    per_cp = abs(cp - cp_prev) / max(abs(cp), 1e-12)
    history = dict(
        t=np.arange(n_steps) * dt,
        C_T=thrust / (q * area),
        C_Y=lateral / (q * area),
        C_P=p_moment / (q * U * area),
        C_P_panel=p_panel / (q * U * area),
    )
    return (
        dict(
            C_T=ct,
            C_P=cp,
            efficiency=ct / cp if cp != 0 else float("nan"),
            CY1_amplitude=float(abs(c1)),
            # phase of C_Y's first harmonic relative to h(t) = h0 cos(w t)
            CY1_phase_deg=float(math.degrees(np.angle(c1))),
            periodicity=max(per_ct, per_cp),
            periodicity_C_T=per_ct,
            periodicity_C_P=per_cp,
            C_T_prev_cycle=ct_prev,
            C_P_prev_cycle=cp_prev,
            C_P_panel_route=cp_panel,
            C_P_panel_route_quarter=cp_panel_bv,
            power_route_rel_diff=abs(cp_panel - cp) / max(abs(cp), 1e-12),
        ),
        history,
    )


def spanwise_panels(
    aspect_ratio: float, ns_per_ar: float, ns_min: int, ns_max: int
) -> int:
    """Spanwise panel count: round(ns_per_ar * AR), clipped to [ns_min, ns_max]."""
    return min(ns_max, max(ns_min, int(round(ns_per_ar * aspect_ratio))))


def run_one(args, case: str, aspect_ratio: float, steps: int, log):
    theta0 = THETA0 if case == "paper" else 0.0
    case_label = case + getattr(args, "case_suffix", "")
    ns = spanwise_panels(aspect_ratio, args.ns_per_ar, args.ns_min, args.ns_max)
    movement = build_movement(
        aspect_ratio, theta0, steps, args.cycles, args.nc, ns,
        args.chordwise_spacing, args.spanwise_spacing, args.max_wake_cycles,
    )
    max_alpha = check_kinematics(movement, theta0, steps)
    problem = ps.problems.UnsteadyProblem(movement=movement, only_final_results=False)
    solver = ps.unsteady_ring_vortex_lattice_method.UnsteadyRingVortexLatticeMethodSolver(
        unsteady_problem=problem
    )
    t0 = time.perf_counter()
    solver.run(
        prescribed_wake=not args.free_wake,
        calculate_streamlines=False,
        show_progress=False,
    )
    wall = time.perf_counter() - t0
    res, hist = post_process(problem, theta0, steps, args.cycles)
    row = dict(
        case=case_label,
        aspect_ratio=aspect_ratio,
        steps_per_cycle=steps,
        chordwise_panels=args.nc,
        spanwise_panels=ns,
        cycles=args.cycles,
        averaged_cycles=1,  # the last simulated cycle, cycle number `cycles`
        averaged_cycle_index=args.cycles,
        wall_seconds=round(wall, 1),
        solver_seconds=wall,
        max_alpha_deg=round(max_alpha, 4),
        wake="free" if args.free_wake else "prescribed",
        chordwise_spacing=args.chordwise_spacing,
        spanwise_spacing=args.spanwise_spacing,
        spanwise_rule=(
            f"clip(round({args.ns_per_ar:g}*AR),{args.ns_min},{args.ns_max})"
        ),
        max_wake_cycles=args.max_wake_cycles if args.max_wake_cycles else "none",
        pterasoftware_version=_ps_version(),
        **res,
    )
    if args.histories:
        os.makedirs(args.histories, exist_ok=True)
        name = (
            f"{case_label}_AR{aspect_ratio:g}_n{steps}_{args.nc}x{ns}_"
            f"{'free' if args.free_wake else 'pres'}.csv"
        )
        with open(os.path.join(args.histories, name), "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(list(hist))
            for vals in zip(*hist.values()):
                w.writerow([f"{v:.8g}" for v in vals])
    log(
        f"{case_label:5s} AR={aspect_ratio:<4g} n={steps:<4d} {args.nc}x{ns:<3d} "
        f"CT={res['C_T']:.5f} CP={res['C_P']:.5f} (panel {res['C_P_panel_route']:.5f}, "
        f"{res['C_P_panel_route_quarter']:.5f}) "
        f"eta={res['efficiency']:.4f} CY1={res['CY1_amplitude']:.4f} "
        f"per={res['periodicity']:.2e} alpha_max={max_alpha:.3f} wall={wall:.0f}s"
    )
    return row


def run_json(args) -> int:
    """The --one mode: one run, its numbers as a JSON line on stdout."""
    import json

    def log(msg):
        print(f"[{_dt.datetime.now():%H:%M:%S}] {msg}", file=sys.stderr, flush=True)

    case, ar, steps = args.cases[0], args.ar[0], args.steps[0]
    warm_up_seconds = None
    if args.warm_up:
        t0 = time.perf_counter()
        theta0 = THETA0 if case == "paper" else 0.0
        ns = spanwise_panels(ar, args.ns_per_ar, args.ns_min, args.ns_max)
        short = build_movement(ar, theta0, steps, 1, args.nc, ns,
                               args.chordwise_spacing, args.spanwise_spacing,
                               args.max_wake_cycles, num_steps=3)
        problem = ps.problems.UnsteadyProblem(movement=short, only_final_results=False)
        ps.unsteady_ring_vortex_lattice_method.UnsteadyRingVortexLatticeMethodSolver(
            unsteady_problem=problem
        ).run(prescribed_wake=not args.free_wake, calculate_streamlines=False,
              show_progress=False)
        warm_up_seconds = time.perf_counter() - t0
        log(f"warm-up (3 steps) {warm_up_seconds:.1f} s")
    t0 = time.perf_counter()
    row = run_one(args, case, ar, steps, log)
    whole = time.perf_counter() - t0
    print(json.dumps(dict(
        case=row["case"], aspect_ratio=ar, steps_per_cycle=steps, cycles=args.cycles,
        chordwise_panels=args.nc, spanwise_panels=row["spanwise_panels"],
        wake=row["wake"], C_T=row["C_T"], C_P=row["C_P"],
        C_P_panel_route=row["C_P_panel_route"], periodicity=row["periodicity"],
        solver_seconds=row["solver_seconds"], whole_seconds=whole,
        warm_up_seconds=warm_up_seconds, pterasoftware_version=_ps_version(),
        python=platform.python_version(),
    )), flush=True)
    return 0


def _ps_version() -> str:
    try:
        from importlib.metadata import version

        return version("pterasoftware")
    except Exception:  # pragma: no cover
        return "unknown"


def write_rows(path: str, rows: list[dict]) -> None:
    new = not os.path.exists(path) or os.path.getsize(path) == 0
    with open(path, "a", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=CSV_FIELDS)
        if new:
            w.writeheader()
        for r in rows:
            w.writerow({k: _fmt(r.get(k, "")) for k in CSV_FIELDS})


def _fmt(v):
    if isinstance(v, float):
        return f"{v:.6g}"
    return v


def write_ratios(path: str, out: str, ar_refs: list[float]) -> None:
    """C_T(AR)/C_T(AR_ref), C_P(AR)/C_P(AR_ref) for otherwise identical runs.

    One row per run and reference aspect ratio; a run is paired with the
    reference run that shares case, time step, panelling rule, cycles and wake
    settings (the latest such row in the CSV if there are repeats).
    """
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    key_fields = [
        "case", "steps_per_cycle", "chordwise_panels", "spanwise_rule", "cycles",
        "wake", "chordwise_spacing", "spanwise_spacing", "max_wake_cycles",
    ]
    latest = {}
    for r in rows:  # later rows override earlier ones
        latest[tuple(r[k] for k in key_fields) + (float(r["aspect_ratio"]),)] = r
    out_rows = []
    for ar_ref, (key, r) in (
        (a, kv)
        for a in ar_refs
        for kv in sorted(latest.items(), key=lambda kv: (kv[0][:-1], kv[0][-1]))
    ):
        ref = latest.get(key[:-1] + (ar_ref,))
        if ref is None:
            continue
        ct, cp = float(r["C_T"]), float(r["C_P"])
        ct0, cp0 = float(ref["C_T"]), float(ref["C_P"])
        out_rows.append(
            dict(
                case=r["case"], aspect_ratio=r["aspect_ratio"],
                steps_per_cycle=r["steps_per_cycle"],
                chordwise_panels=r["chordwise_panels"],
                spanwise_panels=r["spanwise_panels"],
                spanwise_rule=r["spanwise_rule"], wake=r["wake"],
                reference_AR=f"{ar_ref:g}",
                C_T=r["C_T"], C_P=r["C_P"],
                C_T_ratio=f"{ct / ct0:.5f}", C_P_ratio=f"{cp / cp0:.5f}",
                efficiency_ratio=f"{(ct / cp) / (ct0 / cp0):.5f}",
            )
        )
    if not out_rows:
        return
    with open(out, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(out_rows[0]))
        w.writeheader()
        w.writerows(out_rows)


BASE_RULE = "clip(round(2*AR),8,32)"


def _is_base(r: dict, nc: int | None = 6) -> bool:
    """Prescribed wake, default spacings and spanwise rule (and nc if given)."""
    return (r["wake"] == "prescribed" and r["chordwise_spacing"] == "uniform"
            and r["spanwise_spacing"] == "cosine" and r["spanwise_rule"] == BASE_RULE
            and (nc is None or int(r["chordwise_panels"]) == nc))


def summarize(path: str) -> str:
    """Markdown tables (used for README.md) from the rows in the CSV at path."""
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    f = float
    lines = ["### All runs", ""]
    hdr = ("| case | AR | n | panels | wake | spacing c/s | C_T | C_P | eta | C_Y1 | "
           "C_P panel (colloc / quarter) | periodicity | wall s |")
    lines += [hdr, "|" + "---|" * (hdr.count("|") - 1)]
    for r in sorted(rows, key=lambda r: (r["case"] != "paper", f(r["aspect_ratio"]),
                                         int(r["chordwise_panels"]),
                                         int(r["spanwise_panels"]), r["wake"],
                                         r["chordwise_spacing"], r["spanwise_spacing"],
                                         int(r["steps_per_cycle"]))):
        lines.append(
            f"| {r['case']} | {f(r['aspect_ratio']):g} | {r['steps_per_cycle']} | "
            f"{r['chordwise_panels']}x{r['spanwise_panels']} | {r['wake']} | "
            f"{r['chordwise_spacing'][:3]}/{r['spanwise_spacing'][:3]} | "
            f"{f(r['C_T']):.4f} | {f(r['C_P']):.4f} | {f(r['efficiency']):.4f} | "
            f"{f(r['CY1_amplitude']):.3f} | {f(r['C_P_panel_route']):.4f} / "
            f"{f(r['C_P_panel_route_quarter']):.4f} | {f(r['periodicity']):.1e} | "
            f"{f(r['wall_seconds']):.0f} |"
        )
    # AR 8 paper grid
    grid = {}
    for r in rows:
        if r["case"] == "paper" and f(r["aspect_ratio"]) == 8 and _is_base(r, None):
            grid[(int(r["chordwise_panels"]), int(r["steps_per_cycle"]))] = r
    if grid:
        ncs = sorted({k[0] for k in grid})
        nts = sorted({k[1] for k in grid})
        for q in ("C_T", "C_P", "efficiency"):
            lines += ["", f"### {q}, paper motion, AR 8, 6..{max(ncs)} chordwise x 16 "
                      "spanwise: rows chordwise panels, columns steps per cycle", "",
                      "| nc \\ n | " + " | ".join(str(n) for n in nts) + " |",
                      "|" + "---|" * (len(nts) + 1)]
            for nc in ncs:
                cells = [f"{f(grid[(nc, n)][q]):.4f}" if (nc, n) in grid else ""
                         for n in nts]
                lines.append(f"| {nc} | " + " | ".join(cells) + " |")
    # first-order Richardson extrapolation in the time step, per (case, AR, mesh)
    groups = {}
    for r in rows:
        if r["wake"] != "prescribed":
            continue
        key = (r["case"], f(r["aspect_ratio"]), r["chordwise_panels"],
               r["spanwise_panels"], r["chordwise_spacing"], r["spanwise_spacing"])
        groups.setdefault(key, {})[int(r["steps_per_cycle"])] = r
    out = []
    for key, by_n in sorted(groups.items()):
        ns = sorted(by_n)
        if len(ns) < 2:
            continue
        n1, n2 = ns[-2], ns[-1]
        if n2 != 2 * n1:
            continue
        vals = []
        for q in ("C_T", "C_P"):
            x1, x2 = f(by_n[n1][q]), f(by_n[n2][q])
            order = ""
            if len(ns) >= 3 and ns[-3] * 2 == n1:
                x0 = f(by_n[ns[-3]][q])
                if (x1 - x2) != 0 and (x0 - x1) / (x1 - x2) > 0:
                    order = f"{math.log2((x0 - x1) / (x1 - x2)):.2f}"
            vals += [f"{2 * x2 - x1:.4f}", order]
        ct_x, cp_x = f(vals[0]), f(vals[2])
        out.append(
            f"| {key[0]} | {key[1]:g} | {key[2]}x{key[3]} {key[4][:3]}/{key[5][:3]} | "
            f"{n1}->{n2} | "
            f"{vals[0]} | {vals[1]} | {vals[2]} | {vals[3]} | {ct_x / cp_x:.4f} |"
        )
    if out:
        lines += ["", "### First-order Richardson extrapolation in the time step "
                  "(2 X(2n) - X(n)), observed order from three n", "",
                  "| case | AR | panels | from n | C_T extrap | order C_T | "
                  "C_P extrap | order C_P | eta extrap |", "|" + "---|" * 9] + out
    lines += ["", "### Continuum estimate: fit X = X0 + a (40/n) + b (6/nc)", "",
              continuum_fit_table(rows)]
    lines += ["", "### Ratios (same mesh rule, same n; from the ratio CSV logic)", "",
              ratio_table(rows)]
    return "\n".join(lines)


def ratio_table(rows: list[dict]) -> str:
    """C_T and C_P of AR 2, 4, 8 relative to AR 8 and of AR 8 relative to AR 32."""
    f = float
    by = {}
    for r in rows:
        key = (r["case"], r["wake"], r["chordwise_spacing"], r["spanwise_spacing"],
               r["spanwise_rule"], int(r["chordwise_panels"]),
               int(r["steps_per_cycle"]))
        by.setdefault(key, {})[f(r["aspect_ratio"])] = r
    out = ["| case | mesh (nc, rule) | wake | n | C_T 2/8 | C_T 4/8 | C_T 8/32 | "
           "C_P 2/8 | C_P 4/8 | C_P 8/32 | eta 2/8 | eta 8/32 |", "|" + "---|" * 12]
    for key, ars in sorted(by.items(), key=lambda kv: (kv[0][0] != "paper", kv[0][1:])):
        if 8.0 not in ars or len(ars) < 2:
            continue

        def rat(q, a, b):
            if a in ars and b in ars:
                return f"{f(ars[a][q]) / f(ars[b][q]):.4f}"
            return ""

        out.append(
            f"| {key[0]} | {key[5]}, {key[4]} | {key[1]} | {key[6]} | "
            f"{rat('C_T', 2.0, 8.0)} | {rat('C_T', 4.0, 8.0)} | {rat('C_T', 8.0, 32.0)} | "
            f"{rat('C_P', 2.0, 8.0)} | {rat('C_P', 4.0, 8.0)} | {rat('C_P', 8.0, 32.0)} | "
            f"{rat('efficiency', 2.0, 8.0)} | {rat('efficiency', 8.0, 32.0)} |"
        )
    return "\n".join(out)


def continuum_fit_table(rows: list[dict]) -> str:
    """Least-squares fit X(nc, n) = X0 + a (40/n) + b (6/nc) per case and AR.

    Uses every prescribed-wake, uniform-chordwise, cosine-spanwise run of that
    case and aspect ratio whose spanwise count follows the default rule, with
    nc in {6, 12} and n in {40, 80, 160} (the same design for every AR); X0 is
    the estimate of the dt -> 0, nc -> infinity limit of PteraSoftware's scheme
    (both errors are observed to be first order, see README.md).
    """
    groups = {}
    for r in rows:
        if (r["wake"] != "prescribed" or r["chordwise_spacing"] != "uniform"
                or r["spanwise_spacing"] != "cosine"
                or r["spanwise_rule"] != "clip(round(2*AR),8,32)"):
            continue
        key = (r["case"], float(r["aspect_ratio"]))
        pt = (int(r["chordwise_panels"]), int(r["steps_per_cycle"]))
        if pt[0] not in (6, 12) or pt[1] not in (40, 80, 160):
            continue
        groups.setdefault(key, {})[pt] = r  # later rows override repeats
    fits = {}
    for (case, ar), pts in sorted(groups.items()):
        ncs = {p[0] for p in pts}
        nts = {p[1] for p in pts}
        if len(pts) < 3 or len(ncs) < 2 or len(nts) < 2:
            continue
        keys = sorted(pts)
        A = np.array([[1.0, 40.0 / n, 6.0 / nc] for nc, n in keys])
        res = []
        resid = 0.0
        for q in ("C_T", "C_P"):
            y = np.array([float(pts[k][q]) for k in keys])
            coef, *_ = np.linalg.lstsq(A, y, rcond=None)
            resid = max(resid, float(np.max(np.abs(A @ coef - y))))
            res.append(coef)
        fits[(case, ar)] = (keys, res, resid)
    out = ["| case | AR | runs (nc,n) | C_T0 | a_T | b_T | C_P0 | a_P | b_P | "
           "eta0 | max resid | C_T0/C_T0(AR8) | C_P0/C_P0(AR8) |", "|" + "---|" * 13]
    for (case, ar), (keys, res, resid) in fits.items():
        ref = fits.get((case, 8.0))
        rt = f"{res[0][0] / ref[1][0][0]:.4f}" if ref else ""
        rp = f"{res[1][0] / ref[1][1][0]:.4f}" if ref else ""
        out.append(
            f"| {case} | {ar:g} | {' '.join(f'({a},{b})' for a, b in keys)} | "
            f"{res[0][0]:.4f} | {res[0][1]:+.4f} | {res[0][2]:+.4f} | "
            f"{res[1][0]:.4f} | {res[1][1]:+.4f} | {res[1][2]:+.4f} | "
            f"{res[0][0] / res[1][0]:.4f} | {resid:.4f} | {rt} | {rp} |"
        )
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ar", type=float, nargs="+", default=[2.0, 4.0, 8.0],
                    help="aspect ratios b/c (default 2 4 8)")
    ap.add_argument("--steps", type=int, nargs="+", default=[40, 80],
                    help="time steps per cycle (default 40 80)")
    ap.add_argument("--cases", nargs="+", default=["paper", "heave"],
                    choices=["paper", "heave"])
    ap.add_argument("--cycles", type=int, default=5, help="cycles simulated (default 5)")
    ap.add_argument("--nc", type=int, default=6, help="chordwise panels (default 6)")
    ap.add_argument("--ns-per-ar", type=float, default=2.0,
                    help="spanwise panels per unit aspect ratio (default 2)")
    ap.add_argument("--ns-min", type=int, default=8,
                    help="minimum spanwise panels (default 8)")
    ap.add_argument("--ns-max", type=int, default=32,
                    help="maximum spanwise panels (default 32)")
    ap.add_argument("--chordwise-spacing", default="uniform",
                    choices=["uniform", "cosine"])
    ap.add_argument("--spanwise-spacing", default="cosine",
                    choices=["uniform", "cosine"])
    ap.add_argument("--free-wake", action="store_true",
                    help="free (force-free) wake instead of the prescribed wake")
    ap.add_argument("--max-wake-cycles", type=int, default=None,
                    help="truncate the wake to this many cycles (default: keep all)")
    ap.add_argument("--ar-ref", type=float, nargs="+", default=[8.0, 32.0],
                    help="aspect ratios the ratios are taken against (default 8 32)")
    ap.add_argument("--out", default="pterasoftware_reference.csv")
    ap.add_argument("--ratios-out", default="pterasoftware_reference_ratios.csv")
    ap.add_argument("--histories", default=None,
                    help="directory for per-step C_T, C_Y, C_P histories (optional)")
    ap.add_argument("--st-te", type=float, default=0.3,
                    help="trailing-edge Strouhal number of the motion (default 0.3 "
                    "= the module constants; 0.5 tabulated); non-default values "
                    "append _st<value> to the case name in the CSV")
    ap.add_argument("--summarize", action="store_true",
                    help="only print markdown tables from --out and exit")
    ap.add_argument("--one", action="store_true",
                    help="run the first of --cases, --ar, --steps only, write no CSV and "
                    "print one JSON line (C_T, C_P, wall seconds) on stdout; the log "
                    "goes to stderr")
    ap.add_argument("--warm-up", action="store_true",
                    help="with --one: first run 3 steps of the same mesh (not timed)")
    args = ap.parse_args(argv)
    args.case_suffix = select_motion(args.st_te)
    if args.summarize:
        print(summarize(args.out))
        return 0
    if args.one:
        return run_json(args)

    def log(msg):
        print(f"[{_dt.datetime.now():%H:%M:%S}] {msg}", flush=True)

    log(
        f"pterasoftware {_ps_version()}, python {platform.python_version()}, "
        f"k = w c / 2U = {OMEGA * CHORD / (2 * U):.4f}, "
        f"St_A = 2 f h0 / U = {2 * FREQ * H0 / U:.4f}, "
        f"St_TE = {args.st_te:g}: h0 = {H0!r}, theta0 = {THETA0!r}, "
        f"f = {FREQ!r}, phi = {PHI_DEG!r} deg"
    )
    for case in args.cases:
        for steps in args.steps:
            for ar in args.ar:
                row = run_one(args, case, ar, steps, log)
                write_rows(args.out, [row])
    write_ratios(args.out, args.ratios_out, args.ar_ref)
    return 0


if __name__ == "__main__":
    sys.exit(main())
