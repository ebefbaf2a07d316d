"""The free body's recoil by linear theory: body and fin as linear oscillators driven by the
fin's first-harmonic loads (Theodorsen's, :func:`caudal.flow.linear.garrick`).

Small motions about a straight path at a constant forward speed ``U``: the body's lateral
displacement ``Y`` and heading ``psi``, complex amplitudes at the beat frequency ``w``; the fin's
pivot then sways ``y_p = Y - d psi + h`` and the fin turns ``phi = psi + theta`` in the water's
frame (``h, theta`` the joints' prescribed motion, ``d`` the joint behind the centre of mass).
``docs/theory.md`` section 12 derives the equations; this module solves them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from caudal.flow.free_body import FreeBody
from caudal.flow.linear import garrick

__all__ = ["LinearRecoil", "linear_recoil"]


@dataclass(frozen=True)
class LinearRecoil:
    """Complex amplitudes (``x(t) = Re(x e^{i w t})``) of linear recoil.

    Attributes
    ----------
    sway, yaw : complex
        The body's lateral displacement Y [m] and heading psi [rad] at its centre of mass.
    pivot, angle : complex
        The fin's pivot sway y_p [m] and angle phi [rad] in the water's frame.
    """

    sway: complex
    yaw: complex
    pivot: complex
    angle: complex


def linear_recoil(body: FreeBody, *, density: float, speed: float, chord: float, pivot: float,
                  frequency: float, heave: complex, pitch: complex) -> LinearRecoil:
    """Recoil of ``body`` whose joints drive sway ``heave`` [m] and yaw ``pitch`` [rad]
    (complex amplitudes) at ``frequency`` [Hz], forward ``speed`` [m/s]; the fin's section of
    ``chord`` [m] and pivot ``pivot`` (chords behind the leading edge).

    The body's cross-flow drag (quadratic) is left out; the heading controller is linear and
    kept. The fin's mass is taken at its pivot's axis with ``x_cg`` (along its chord).
    """
    w = 2 * np.pi * frequency
    iw = 1j * w
    s, d, u = body.span, body.joint_offset, speed
    # the fin's lift and moment per metre, linear in the pivot's sway and the fin's angle
    unit = [garrick(density=density, speed=u, chord=chord, pivot=pivot, frequency=frequency,
                    heave=a, pitch=b) for a, b in ((1.0, 0.0), (0.0, 1.0))]
    fin = body.fin
    m_f, s_f, i_f = fin.mass * s, fin.mass * fin.x_cg * s, fin.inertia * s

    # unknowns q = (Y, psi); the fin's motion y_p = Y - d psi + h, phi = psi + theta
    motion = np.array([[1.0, -d], [0.0, 1.0]], dtype=complex)
    given = np.array([heave, pitch], dtype=complex)
    loads = s * np.array([[unit[0].lift, unit[1].lift], [unit[0].moment, unit[1].moment]])
    inertia = iw**2 * np.array([[m_f, s_f], [s_f, i_f]])
    # the joints' force and moment on the fin: F_j = inertia (y_p, phi) - loads (y_p, phi)
    on_fin = inertia - loads
    j_t = body.yaw_inertia + body.added_yaw
    wc = 2 * np.pi / body.heading_period if body.heading_period > 0 else 0.0
    munk = body.added_sway - body.added_surge
    body_matrix = np.array([
        [(body.mass + body.added_sway) * iw**2, -munk * u * iw],
        [munk * u * iw, j_t * iw**2 - munk * u * u + j_t * (wc * wc + 2 * wc * iw)]])
    # the body feels -F_j at its joint, and its moment about the centre of mass d F_j - M_j
    reaction = np.array([[-1.0, 0.0], [d, -1.0]])
    lhs = body_matrix - reaction @ on_fin @ motion
    rhs = reaction @ on_fin @ given
    y, psi = np.linalg.solve(lhs, rhs)
    fin_motion = motion @ np.array([y, psi]) + given
    return LinearRecoil(complex(y), complex(psi), complex(fin_motion[0]), complex(fin_motion[1]))
