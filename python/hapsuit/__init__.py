"""hapsuit: software for a wireless wearable haptic data suit.

Upper-body motion capture from 9-axis IMUs and dual-arm robot teleoperation with force feedback
at the fingers. The algorithms live in the Rust core (``hapsuit._core``); this package is the
application and the API users script against. Conventions: ``spec/`` and SPEC.md (quaternions
``[w, x, y, z]``, sensor to earth, earth frame NWU, SI units).
"""

from hapsuit._core import __version__

# --- orientation ---
from hapsuit.orientation import METHODS, OrientationFilter, estimate_orientation, method_parameters

# --- arm motion capture ---
from hapsuit import arms

# --- robot kinematics, teleoperation and haptics ---
from hapsuit.robots.model import RobotModel

__all__ = [
    "__version__",
    # --- orientation ---
    "METHODS",
    "OrientationFilter",
    "estimate_orientation",
    "method_parameters",

    # --- arm motion capture ---
    "arms",

    # --- robot kinematics, teleoperation and haptics ---
    "RobotModel",
]
