"""Numerics: the homogeneous cooling solver (levels 0/1) and, later, the py-pde field solver.

No physics formula lives here: rates and coefficients come from :mod:`closures`.
"""
