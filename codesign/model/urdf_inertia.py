"""A URDF link's rotational inertia: its principal moments, and the repairs vendors' files need.

CAD exports carry inertias that miss positive semi-definiteness by numerical noise: a principal
moment of -1e-12 kg·m² on a link whose largest is 1e-3, or a dummy part (an antenna of 1e-6 kg
on the fixed base) with off-diagonal entries as large as its moments. Neither changes the
dynamics, so both are clipped to the nearest positive semi-definite matrix, with a warning naming
the link. Anything else that is not positive semi-definite is an error: on a link that moves it
changes the torques the motors are sized for.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np

from codesign.model.urdf_reader import UrdfChecker

INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
NOISE_FRACTION = 1.0e-6
"""A negative principal moment within this fraction of the link's largest one is noise."""
SMALL_INERTIA = 1.0e-9
"""Principal moment in kg·m² below which a body with mass gets a warning."""
_ROUNDING = 1.0e-12
"""A negative moment within this fraction of the largest is the eigenvalue formula's own
rounding on a singular matrix (a thin rod), not the file's: left alone."""
_PSD_HINT = "ixy, ixz, iyz are matrix entries: check their signs and size"


def check_inertia(
    checker: UrdfChecker, link: ET.Element, el: ET.Element, mass: float, *, static: bool
) -> None:
    """Check one link's <inertia>; repair it in place when it misses PSD only harmlessly.

    Args:
        checker: Collects the errors and warnings.
        link: The <link> element.
        el: Its <inertial>/<inertia> element, numbers already checked.
        mass: The link's mass, kg.
        static: Whether the link is welded to the root link (fixed or locked joints only), so
            that its inertia never enters the dynamics.
    """
    values = [float(el.get(key, "0")) for key in INERTIA_KEYS]
    low, mid, high = principal_moments(*values)
    scale = max(abs(low), abs(high))
    shown = f"principal moments {low:.3g}, {mid:.3g}, {high:.3g} kg·m²"
    if low < -NOISE_FRACTION * scale:
        if not static:
            checker.error(link, el, f"<inertia> is not positive semi-definite ({shown})", _PSD_HINT)
            return
        _clip_to_psd(el, values)
        text = f"<inertia> is not positive semi-definite ({shown}) on a link that never moves"
        checker.warn(link, el, f"{text}: clipped to the nearest PSD matrix")
    elif low < -_ROUNDING * scale:
        _clip_to_psd(el, values)
        text = f"<inertia> misses positive semi-definiteness by rounding ({shown})"
        checker.warn(link, el, f"{text}: clipped to the nearest PSD matrix")
    elif low + mid < high - 1e-4 * scale:
        text = f"<inertia> {shown} break the triangle inequality I1 + I2 >= I3 (not physical)"
        checker.warn(link, el, text)
    elif mass > 0 and low < SMALL_INERTIA and not static:
        checker.warn(link, el, f"<inertia> is nearly singular ({shown}) for {mass:g} kg")


def _clip_to_psd(el: ET.Element, values: list[float]) -> None:
    """Replace the inertia entries of `el` by the matrix with the negative moments set to 0."""
    ixx, ixy, ixz, iyy, iyz, izz = values
    matrix = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    moments, axes = np.linalg.eigh(matrix)
    clipped = (axes * np.clip(moments, 0.0, None)) @ axes.T
    entries = (clipped[0, 0], clipped[0, 1], clipped[0, 2], clipped[1, 1], clipped[1, 2])
    for key, value in zip(INERTIA_KEYS, (*entries, clipped[2, 2]), strict=True):
        el.set(key, f"{value:.17g}")


def principal_moments(
    ixx: float, ixy: float, ixz: float, iyy: float, iyz: float, izz: float
) -> tuple[float, float, float]:
    """Eigenvalues, ascending, of a symmetric 3x3 matrix (closed form, Smith 1961)."""
    off = ixy * ixy + ixz * ixz + iyz * iyz
    if off == 0.0:
        a, b, c = sorted((ixx, iyy, izz))
        return a, b, c
    q = (ixx + iyy + izz) / 3.0
    p = math.sqrt(((ixx - q) ** 2 + (iyy - q) ** 2 + (izz - q) ** 2 + 2.0 * off) / 6.0)
    bxx, byy, bzz = ((v - q) / p for v in (ixx, iyy, izz))
    bxy, bxz, byz = (v / p for v in (ixy, ixz, iyz))
    det = bxx * (byy * bzz - byz * byz) - bxy * (bxy * bzz - byz * bxz)
    det += bxz * (bxy * byz - byy * bxz)
    phi = math.acos(max(-1.0, min(1.0, det / 2.0))) / 3.0
    high = q + 2.0 * p * math.cos(phi)
    low = q + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)
    return low, 3.0 * q - high - low, high
