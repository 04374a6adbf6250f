"""How the robot lies when the actuators come back: belly, side or back, from the gravity direction in the base frame.

The class is read from z = the z-component of the projected gravity (unit gravity in the base frame; (0, 0, -1)
upright), i.e. z = -cos(tilt) with tilt the angle between the base z-axis and the world's up:

- belly: z < -cos(60 deg) = -0.5, the base z-axis within 60 deg of up (upright, lying on the belly);
- back:  z > +cos(60 deg) = +0.5, the base z-axis within 60 deg of down (upside down);
- side:  the rest, a tilt of 60-120 deg.

The bands are symmetric about the horizontal, so belly and back are the mirror cases and each keeps a third
of the tilt range; yaw and the roll/pitch split do not matter. An episode whose actuators never came back
within its horizon has no landing ("none").
"""

from __future__ import annotations

import math

import numpy as np

TILT_LIMIT_DEG = 60.0
GRAVITY_Z_LIMIT = math.cos(math.radians(TILT_LIMIT_DEG))  # 0.5

BELLY, SIDE, BACK, NONE = 0, 1, 2, -1
NAMES = {BELLY: "belly", SIDE: "side", BACK: "back", NONE: "none"}
CLASSES = (BELLY, SIDE, BACK)

DESCRIPTION = (f"base orientation when the actuators come back, from the projected gravity's z-component gz: "
               f"belly gz < -{GRAVITY_Z_LIMIT:.2f} (base z-axis within {TILT_LIMIT_DEG:.0f} deg of up), "
               f"back gz > +{GRAVITY_Z_LIMIT:.2f} (within {TILT_LIMIT_DEG:.0f} deg of down), side the rest; "
               f"none: the actuators never came back")


def classify(gravity_z: np.ndarray) -> np.ndarray:
    """(n,) int8 landing codes of projected-gravity z-components; NaN (no onset) gives NONE."""
    gz = np.asarray(gravity_z, dtype=float)
    codes = np.full(gz.shape, SIDE, dtype=np.int8)
    codes[gz < -GRAVITY_Z_LIMIT] = BELLY
    codes[gz > GRAVITY_Z_LIMIT] = BACK
    codes[np.isnan(gz)] = NONE
    return codes


def success_by_landing(landing: np.ndarray, success: np.ndarray, final_gravity_z: np.ndarray) -> dict[str, dict]:
    """Per class: episodes, their share, successes and success rate, and how many end upright (the belly band
    at the horizon: righted, whether or not standing) and their rate (rates None where a class has no episode).

    "none" is listed only when some episode has no landing.
    """
    upright = classify(final_gravity_z) == BELLY
    total = max(len(landing), 1)
    out = {}
    for code in (*CLASSES, NONE):
        mask = landing == code
        n = int(mask.sum())
        if code == NONE and n == 0:
            continue
        k, u = int(success[mask].sum()), int(upright[mask].sum())
        out[NAMES[code]] = {"episodes": n, "share": n / total, "successes": k,
                            "success_rate": k / n if n else None, "upright": u, "upright_rate": u / n if n else None}
    return out
