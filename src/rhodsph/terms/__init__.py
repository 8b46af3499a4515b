"""One module per physical or numerical term. Each exposes inline numba pair functions that the
fused neighbour passes of :mod:`rhodsph.rhs` call; none loops over particles itself.

Pair notation (PySPH-like): i the particle being updated, j a neighbour, e = (x_i - x_j)/r,
s = -e the unit vector from i to j, dwij = W'(r) <= 0, so grad_i W_ij = dwij * e. A pair force
is returned as the coefficient c of e (force c e on i).
"""
