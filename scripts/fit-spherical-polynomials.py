#!/usr/bin/env python3
"""Prints the polynomial fits of renderer/wavefront/spherical_rectangle_lanes.h (its kAtanFit,
kSinFit and kCosFit): Chebyshev fits by mpmath at 40 digits, on z = t^2, highest degree first,
of the lowest degree whose error is under 2e-18. Needs mpmath (not a build dependency)."""
import mpmath as mp

mp.mp.dps = 40


def ratio(f):
    return lambda z: f(mp.sqrt(z), z)


FITS = [
    ("kAtanFit", lambda t, z: (mp.atan(t) / t - 1) / z, mp.tan(mp.pi / 8) ** 2),
    ("kSinFit", lambda t, z: (mp.sin(t) / t - 1) / z, (mp.pi / 4) ** 2),
    ("kCosFit", lambda t, z: (mp.cos(t) - 1) / z, (mp.pi / 4) ** 2),
]

for name, f, z_max in FITS:
    for degree in range(5, 13):
        coefficients, error = mp.chebyfit(ratio(f), [0, z_max], degree + 1, error=True)
        if error < 2e-18:
            break
    print(f"{name} (degree {degree}, error {mp.nstr(error, 2)}):")
    print("  {" + ", ".join(repr(float(c)) for c in coefficients) + "}")
