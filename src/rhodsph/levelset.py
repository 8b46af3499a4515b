"""Free-surface detection, level set and free-surface length [Marrone et al. 2010, physics.md §7].

The surface energy is measured geometrically, independently of the SPH surface-tension force:
E_sigma = sigma L_F, with L_F the length of the phi = 0 contours of a level set built from the
particles on a Cartesian mesh.

Pipeline for one snapshot (``measure``):

1. Geometry [std]: neighbour list within R_W = kernel_ratio dx, lambda_i, L_i, S_i = sum grad W V
   (``renormalisation.geometry``). Geometric outward normal n_i = -L_i S_i / |L_i S_i|.
2. Free-surface detection [paper, Marrone 2010] (``free_surface``): lambda_i <= 0.2 => surface,
   lambda_i > 0.75 => interior, otherwise the "umbrella" scan: T = x_i + h_s n_i, h_s = R_W/3,
   tau_i = n_i rotated by +90 deg; i is interior if any neighbour j has
   (|x_j - x_i| >= sqrt2 h_s and |x_j - T| < h_s) or
   (|x_j - x_i| <  sqrt2 h_s and |n_i.(x_j - T)| + |tau_i.(x_j - T)| < h_s), surface otherwise.
3. Mesh [physics.md §7]: spacing MESH_RATIO dx (= dx/2) over the particles' bounding box plus a
   margin of 2h + MARGIN_CELLS cells, so every contour closes inside the mesh.
4. Level set [physics.md §7; the smoothing and the inside test are derived here], positive in the
   fluid, at each node g, with s the nearest free-surface particle within R_W = 2h:
   - The signed distance to the free surface along the normals, plus dx/2 because particles sit
     dx/2 inside the true surface (without it a disc's perimeter is biased by -1/(2N)):
     phi = dx/2 - n.(g - x_p). Taken from s alone, the contour follows the staircase of a lattice
     (adjacent surface particles sit up to 0.7 dx apart in depth) and comes out jagged: +11 % in
     length on a clipped Cartesian disc. So the distance is averaged over the free-surface particles
     j facing the same way as s (n_j.n_s >= NORMAL_COS, which keeps the two faces of a thin neck
     apart) with weights W(|g - x_j|, AVERAGE_RATIO h) (support 2 R_W = 8 dx):
     phi = 1/2 (phi_t + phi_c), where
     phi_t = <dx/2 - n_j.(g - x_j)> (each particle's tangent line; on a circle it bends the contour
     out by R<theta^2>/2) and phi_c = dx/2 - n.(g - <x_j>) with n = <n_j>/|<n_j>| (the mean line
     through the weighted centroid; bends it in by as much). Their mean is unbiased to second
     order in the angle the weights span: on ring discs |L_F/2 pi R - 1| < 4e-5 from N = 20 on,
     on clipped Cartesian discs +0.6 % (N = 20), +0.17 % (40), +0.22 % (80), against +0.60,
     +0.27, +0.41 % for the Shepard contour (the staircase roughness does not shrink with N).
   - A free-surface particle without a normal (|L S| R_W < NORMAL_MIN: isolated particles,
     single-file threads) as s is a disc: phi = dx/2 - |g - x_s|.
   - Inside/outside test, which fixes the sign where the distance cannot be trusted:
     (a) a node with no free-surface particle within 2h is inside iff the Shepard sum c(g) >= 1/2
         (phi = +2h), otherwise outside (phi = -2h): deep in the fluid c ~ 1, far outside c = 0;
     (b) a node farther than OUTSIDE_RADIUS dx (= dx) from every particle is outside:
         phi = min(phi, dx - r_nearest). The true surface lies dx/2 from the particles, so this
         only removes spurious "inside" regions that a badly oriented normal (thread tips,
         corners, noisy normals) would push away from the fluid.
   - phi is clipped to [-2h, 2h].
5. L_F = total length of the closed phi = 0 contours (scikit-image marching squares, summed over
   every closed piece: break-up gives several drops, a bubble adds its own contour, but a
   pinhole, a hole enclosing less than one particle's area PINHOLE_AREA dx^2 or narrower on
   average (2 area/length) than PINHOLE_WIDTH dx, does not); n_drops =
   the number of closed contours enclosing fluid (counter-clockwise around phi > 0; holes wind the
   other way).
6. Cross-check: the c = 1/2 contour of the Shepard sum c(x) = sum_j V_j W(x - x_j) on the same mesh
   (L_shepard), and the SPH estimate L_SPH = sum_i V_i delta_F,i, delta_F,i = 2 |S_i| (physics.md §4).

All per-particle and per-node loops are numba gather loops (each iteration writes only its own
entries), so results do not depend on the thread count.
"""
from __future__ import annotations

import json
import logging
import math
import time

import numpy as np
from numba import njit, prange

from .cases import sigma_from_we
from .errors import InputError
from .io import ENERGY_UNITS
from .kernel import w
from .neighbours import cell_grid, neighbour_list
from .renormalisation import geometry

log = logging.getLogger(__name__)

DETECT_SURFACE_LAMBDA = 0.2  # lambda <= this: free surface without further test [Marrone 2010]
DETECT_INTERIOR_LAMBDA = 0.75  # lambda > this: interior without further test [Marrone 2010]
UMBRELLA_RATIO = 1.0 / 3.0  # h_s = R_W/3 [Marrone 2010]
MESH_RATIO = 0.5            # mesh spacing / dx (physics.md §7: <= 1/2)
MARGIN_CELLS = 3            # mesh margin beyond 2h, in mesh cells
OUTSIDE_RADIUS = 1.0        # nodes farther than this * dx from every particle are outside
AVERAGE_RATIO = 2.0         # phi averages the surface distance with W(r, AVERAGE_RATIO h)
NORMAL_COS = 0.5            # ... of the surface particles with n_j.n_nearest >= this
NORMAL_MIN = 1e-3           # |L S| R_W below this: the particle has no geometric normal
SHEPARD_LEVEL = 0.5         # the Shepard contour c = 1/2
METHODS = ("levelset", "shepard")


# ---------------------------------------------------------------------------------------------
# input checks
# ---------------------------------------------------------------------------------------------
def _check_positive(name, value):
    if isinstance(value, bool):
        raise InputError(f"{name} must be a positive finite number, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a positive finite number, got {value!r}") from None
    if not (v > 0.0 and math.isfinite(v)):
        raise InputError(f"{name} must be a positive finite number, got {value!r}")
    return v


def _check_cloud(x, y, vol, dx, kernel_ratio):
    """Validate one snapshot; returns contiguous float arrays (x, y, vol) and floats (dx, ratio)."""
    dx = _check_positive("dx", dx)
    kernel_ratio = _check_positive("kernel_ratio", kernel_ratio)
    arrs = []
    for name, a in (("x", x), ("y", y)):
        a = np.ascontiguousarray(a, dtype=np.float64)
        if a.ndim != 1:
            raise InputError(f"{name} must be a 1-D array of positions, got shape {a.shape}")
        arrs.append(a)
    x, y = arrs
    if x.size != y.size:
        raise InputError(f"x and y must have equal length, got {x.size} and {y.size}")
    if x.size == 0:
        raise InputError("the snapshot is empty: x and y hold no particles")
    for name, a in (("x", x), ("y", y)):
        bad = int(np.count_nonzero(~np.isfinite(a)))
        if bad:
            raise InputError(f"{name} contains non-finite positions ({bad} of {a.size} particles)")
    if vol is None:
        vol = np.full(x.size, dx * dx)
    else:
        vol = np.asarray(vol, dtype=np.float64)
        if vol.ndim > 1 or (vol.ndim == 1 and vol.size != x.size):
            raise InputError(f"vol must be a scalar or an array of length {x.size}, got shape {vol.shape}")
        vol = np.ascontiguousarray(np.broadcast_to(vol, x.shape), dtype=np.float64)
        if not np.all(np.isfinite(vol)) or np.any(vol <= 0.0):
            raise InputError("vol (particle volumes m/rho) must be positive and finite")
    return x, y, vol, dx, kernel_ratio


# ---------------------------------------------------------------------------------------------
# free-surface detection
# ---------------------------------------------------------------------------------------------
@njit(cache=True, parallel=True)
def _umbrella(x, y, lam, nrx, nry, start, nbr, hs, lam_surface, lam_interior):
    """Marrone 2010 detection: lambda thresholds, then the umbrella scan for doubtful particles."""
    n = x.size
    flag = np.zeros(n, dtype=np.bool_)
    r_cone = math.sqrt(2.0) * hs
    for i in prange(n):
        li = lam[i]
        if li <= lam_surface:
            flag[i] = True
            continue
        if li > lam_interior:
            continue
        ex = nrx[i]
        ey = nry[i]
        tx = -ey
        ty = ex
        tpx = x[i] + hs * ex
        tpy = y[i] + hs * ey
        interior = False
        for k in range(start[i], start[i + 1]):
            j = nbr[k]
            xji = x[j] - x[i]
            yji = y[j] - y[i]
            rji = math.sqrt(xji * xji + yji * yji)
            xjt = x[j] - tpx
            yjt = y[j] - tpy
            if rji >= r_cone:
                if math.sqrt(xjt * xjt + yjt * yjt) < hs:
                    interior = True
                    break
            elif abs(ex * xjt + ey * yjt) + abs(tx * xjt + ty * yjt) < hs:
                interior = True
                break
        flag[i] = not interior
    return flag


def _normals(l11, l12, l22, sx, sy, rw):
    """Geometric outward normals n = -L S / |L S| and whether each is defined."""
    gx = -(l11 * sx + l12 * sy)
    gy = -(l12 * sx + l22 * sy)
    norm = np.hypot(gx, gy)
    valid = norm * rw > NORMAL_MIN
    safe = np.where(valid, norm, 1.0)
    return np.where(valid, gx / safe, 0.0), np.where(valid, gy / safe, 0.0), valid


def _detect(x, y, vol, dx, kernel_ratio):
    """Geometry and detection for validated input: dict of per-particle arrays."""
    rw = kernel_ratio * dx
    h = 0.5 * rw
    start, nbr = neighbour_list(x, y, rw)
    lam, l11, l12, l22, sx, sy = geometry(x, y, vol, start, nbr, h)
    nrx, nry, valid = _normals(l11, l12, l22, sx, sy, rw)
    flag = _umbrella(x, y, lam, nrx, nry, start, nbr, UMBRELLA_RATIO * rw,
                     DETECT_SURFACE_LAMBDA, DETECT_INTERIOR_LAMBDA)
    return {"surface": flag, "nx": nrx, "ny": nry, "normal_valid": valid, "lam": lam,
            "delta_F": 2.0 * np.hypot(sx, sy)}


def free_surface(x, y, vol, dx, kernel_ratio=4.0):
    """Free-surface flags (True on the surface) by Marrone et al. 2010 [physics.md §7].

    ``vol`` is the particle volume m/rho (scalar, array, or None for dx^2); R_W = kernel_ratio dx.
    """
    x, y, vol, dx, kernel_ratio = _check_cloud(x, y, vol, dx, kernel_ratio)
    return _detect(x, y, vol, dx, kernel_ratio)["surface"]


# ---------------------------------------------------------------------------------------------
# mesh fields: level set phi and Shepard sum c
# ---------------------------------------------------------------------------------------------
@njit(cache=True, inline="always")
def _cell_range(g, g0, cell, n):
    """Cells of a grid (origin g0, side cell, n cells) that can hold points within cell of g."""
    c = int(math.floor((g - g0) / cell))
    return max(c - 1, 0), min(c + 1, n - 1)


@njit(cache=True, parallel=True)
def _mesh_fields(x, y, vol, grid, sx, sy, snx, sny, svalid, sgrid, mesh, h, offset, r_out,
                 avg_h, normal_cos):
    """phi and c on the mesh nodes (mx0 + ix hm, my0 + iy hm); arrays indexed [iy, ix].

    grid / sgrid: (x0, y0, nx, ny, cell, cell_start, cell_members) of all particles (cells of
    side 2h) and of the free-surface particles (sx, sy, normals snx, sny, svalid; cells of side
    2 max(h, avg_h)).
    """
    gx0, gy0, gnx, gny, cell, cstart, cmem = grid
    sx0, sy0, snxc, snyc, scell, sstart, smem = sgrid
    mx0, my0, hm, nxm, nym = mesh
    phi = np.empty((nym, nxm))
    c = np.empty((nym, nxm))
    rw2 = 4.0 * h * h
    cap = 2.0 * h
    # the most free-surface particles in 3 x 3 cells: size of each row's candidate buffer
    most = 0
    for cc in range(snxc * snyc):
        most = max(most, sstart[cc + 1] - sstart[cc])
    for iy in prange(nym):
        buf = np.empty(9 * most, dtype=np.int64)
        gy = my0 + iy * hm
        ylo, yhi = _cell_range(gy, gy0, cell, gny)
        sylo, syhi = _cell_range(gy, sy0, scell, snyc)
        for ix in range(nxm):
            gx = mx0 + ix * hm
            # all particles: Shepard sum and nearest distance
            xlo, xhi = _cell_range(gx, gx0, cell, gnx)
            csum = 0.0
            rp2 = np.inf
            for yy in range(ylo, yhi + 1):
                for xx in range(xlo, xhi + 1):
                    cc = yy * gnx + xx
                    for q in range(cstart[cc], cstart[cc + 1]):
                        j = cmem[q]
                        ddx = gx - x[j]
                        ddy = gy - y[j]
                        r2 = ddx * ddx + ddy * ddy
                        if r2 < rw2:
                            csum += vol[j] * w(math.sqrt(r2), h)
                            if r2 < rp2:
                                rp2 = r2
            c[iy, ix] = csum
            # free-surface particles within reach: the nearest one, and the candidates kept in
            # buf for the weighted means
            sxlo, sxhi = _cell_range(gx, sx0, scell, snxc)
            rs2 = np.inf
            s = -1
            nb = 0
            for yy in range(sylo, syhi + 1):
                for xx in range(sxlo, sxhi + 1):
                    cc = yy * snxc + xx
                    for q in range(sstart[cc], sstart[cc + 1]):
                        j = smem[q]
                        buf[nb] = j
                        nb += 1
                        ddx = gx - sx[j]
                        ddy = gy - sy[j]
                        r2 = ddx * ddx + ddy * ddy
                        if r2 < rs2 and r2 < rw2:
                            rs2 = r2
                            s = j
            if s < 0:
                # (a) no free-surface particle within 2h: inside iff Shepard c >= 1/2
                phi[iy, ix] = cap if csum >= 0.5 else -cap
                continue
            if not svalid[s]:
                ph = offset - math.sqrt(rs2)
            else:
                # kernel-weighted means over the surface particles facing the same way as the
                # nearest one: of their tangent-line distances (ph_t) and of their positions
                # and normals (the mean line, ph_c)
                num = 0.0
                den = 0.0
                mnx = 0.0
                mny = 0.0
                mx = 0.0
                my = 0.0
                for q in range(nb):
                    j = buf[q]
                    if not svalid[j] or snx[j] * snx[s] + sny[j] * sny[s] < normal_cos:
                        continue
                    ddx = gx - sx[j]
                    ddy = gy - sy[j]
                    wj = w(math.sqrt(ddx * ddx + ddy * ddy), avg_h)
                    if wj > 0.0:
                        num += wj * (offset - (snx[j] * ddx + sny[j] * ddy))
                        den += wj
                        mnx += wj * snx[j]
                        mny += wj * sny[j]
                        mx += wj * sx[j]
                        my += wj * sy[j]
                if den > 0.0:
                    # tangent lines curve the contour out by R<theta^2>/2, the mean line pulls
                    # it in by as much: their mean is unbiased to second order [derived]
                    ph_t = num / den
                    nn = math.sqrt(mnx * mnx + mny * mny)
                    ph_c = offset - (mnx * (gx - mx / den) + mny * (gy - my / den)) / nn
                    ph = 0.5 * (ph_t + ph_c)
                else:
                    ph = offset - (snx[s] * (gx - sx[s]) + sny[s] * (gy - sy[s]))
            # (b) farther than r_out from every particle: outside
            dout = r_out - math.sqrt(rp2)
            if dout < 0.0 and dout < ph:
                ph = dout
            if ph > cap:
                ph = cap
            elif ph < -cap:
                ph = -cap
            phi[iy, ix] = ph
    return phi, c


def _grid(x, y, cell):
    """Cell grid tuple (x0, y0, nx, ny, cell, cell_start, cell_members); empty input: no cells."""
    if x.size == 0:
        return (0.0, 0.0, 1, 1, cell, np.zeros(2, dtype=np.int64), np.zeros(0, dtype=np.int64))
    x0, y0, nx, ny, _, cell_start, cell_members = cell_grid(x, y, cell)
    return (x0, y0, nx, ny, cell, cell_start, cell_members)


def _mesh(x, y, dx, h, mesh_ratio):
    """Origin, spacing and size of the mesh over the bounding box plus 2h + MARGIN_CELLS cells."""
    hm = mesh_ratio * dx
    margin = 2.0 * h + MARGIN_CELLS * hm
    mx0 = float(x.min()) - margin
    my0 = float(y.min()) - margin
    nxm = int(math.ceil((float(x.max()) + margin - mx0) / hm)) + 1
    nym = int(math.ceil((float(y.max()) + margin - my0) / hm)) + 1
    return mx0, my0, hm, nxm, nym


def _fields(x, y, vol, dx, kernel_ratio, det, mesh_ratio=MESH_RATIO):
    """phi, c and the mesh (mx0, my0, hm) for validated input and its detection result."""
    rw = kernel_ratio * dx
    h = 0.5 * rw
    mesh = _mesh(x, y, dx, h, mesh_ratio)
    surf = det["surface"]
    sx = np.ascontiguousarray(x[surf])
    sy = np.ascontiguousarray(y[surf])
    phi, c = _mesh_fields(x, y, vol, _grid(x, y, rw), sx, sy,
                          np.ascontiguousarray(det["nx"][surf]), np.ascontiguousarray(det["ny"][surf]),
                          np.ascontiguousarray(det["normal_valid"][surf]),
                          _grid(sx, sy, 2.0 * max(h, AVERAGE_RATIO * h)), mesh,
                          h, 0.5 * dx, OUTSIDE_RADIUS * dx, AVERAGE_RATIO * h, NORMAL_COS)
    return phi, c, mesh[:3]


# ---------------------------------------------------------------------------------------------
# contours
# ---------------------------------------------------------------------------------------------
def contours(field, level, hm, origin=(0.0, 0.0)):
    """Closed iso-contours of ``field[iy, ix]`` at ``level`` by marching squares (scikit-image).

    Returns (pieces, n_open): pieces is a list of (xy, length, encloses_high) with xy an (n, 2)
    array of positions; encloses_high is True for a contour winding counter-clockwise around
    values above ``level`` (a drop for phi and c) and False for a hole. Open contours (touching
    the mesh edge, which the margin should prevent) are counted in n_open and left out.
    """
    from skimage import measure as skm

    pieces = []
    n_open = 0
    for rc in skm.find_contours(field, level, positive_orientation="high"):
        if rc.shape[0] < 3 or not np.array_equal(rc[0], rc[-1]):
            n_open += 1
            continue
        xy = np.column_stack((origin[0] + hm * rc[:, 1], origin[1] + hm * rc[:, 0]))
        seg = np.diff(xy, axis=0)
        length = float(np.hypot(seg[:, 0], seg[:, 1]).sum())
        area = 0.5 * float(np.sum(xy[:-1, 0] * xy[1:, 1] - xy[1:, 0] * xy[:-1, 1]))
        pieces.append((xy, length, area < 0.0, abs(area)))
    if n_open:
        log.warning("%d open contour(s) at level %g left out: the mesh margin is too small", n_open, level)
    return pieces, n_open


MIN_DROP_AREA = 10.0  # in dx^2: a lone particle's contour encloses 4-7 dx^2, so a drop needs a few particles
# in dx^2: a hole in phi smaller than one particle's area is not a void the particles resolve
# (a gap of one missing particle leaves no hole at all: its neighbours' dx/2 offsets close it).
# Such pinholes appear just inside strongly curved, disordered faces (the bulb ends of the
# break-up scene at N = 40: 3-11 of them, 0-0.4 dx^2 each, adding up to 2.4 % to L_F at one
# snapshot and 0.04 E_K(0) to the W_sigma gap); they are left out of L_F.
PINHOLE_AREA = 1.0
# in dx: a hole whose mean width 2 area/length is under half a particle spacing is a sliver
# between two rows of a disordered face, not a void the particles resolve (a round hole of
# PINHOLE_AREA is 0.56 dx wide, so this removes elongated holes only). At the bulb ends of the
# break-up scene (N = 40, riemann_beta c0-band with balanced) slivers of 1.05-1.18 dx^2 and
# 7-13 dx of contour (0.18-0.35 dx wide) crossed PINHOLE_AREA at single snapshots and added
# 0.06-0.08 E_K(0) to the W_sigma gap, which the Shepard contour and sum V delta_F did not show.
PINHOLE_WIDTH = 0.5

MODEL_CONSTANTS = ("DETECT_SURFACE_LAMBDA", "DETECT_INTERIOR_LAMBDA", "UMBRELLA_RATIO", "MESH_RATIO",
                   "MARGIN_CELLS", "OUTSIDE_RADIUS", "AVERAGE_RATIO", "NORMAL_COS", "NORMAL_MIN",
                   "SHEPARD_LEVEL", "MIN_DROP_AREA", "PINHOLE_AREA", "PINHOLE_WIDTH")


def pinhole_bounds(dx):
    """(area, mean width) below which a hole of the phi = 0 contours is a pinhole, for spacing dx."""
    return PINHOLE_AREA * dx * dx, PINHOLE_WIDTH * dx


def is_pinhole(area, length, pinhole_area, pinhole_width):
    """A hole enclosing less than ``pinhole_area``, or narrower on average (2 area/length) than
    ``pinhole_width``: not a void the particles resolve, left out of the surface length."""
    return area < pinhole_area or 2.0 * area < pinhole_width * length


def _summary(pieces, min_area=0.0, pinhole_area=0.0, pinhole_width=0.0):
    """(total length, drops enclosing >= min_area, fragments: smaller pieces of fluid,
    length without the fragments, pinholes: holes enclosing < pinhole_area or narrower on
    average than pinhole_width (mean width 2 area/length), whose length is left out of both
    lengths)."""
    real = [p for p in pieces if p[2] or not is_pinhole(p[3], p[1], pinhole_area, pinhole_width)]
    length = sum(p[1] for p in real)
    n_high = sum(1 for p in real if p[2] and p[3] >= min_area)
    n_small = sum(1 for p in real if p[2] and p[3] < min_area)
    resolved = sum(p[1] for p in real if not (p[2] and p[3] < min_area))
    return length, n_high, n_small, resolved, len(pieces) - len(real)


# ---------------------------------------------------------------------------------------------
# public one-snapshot API
# ---------------------------------------------------------------------------------------------
def levelset(x, y, dx, vol=None, kernel_ratio=4.0, mesh_ratio=MESH_RATIO):
    """The level set phi (positive in the fluid) and the Shepard sum c on the mesh.

    Returns a dict: ``phi``, ``c`` (arrays [iy, ix]), ``x0``, ``y0``, ``spacing`` (node (ix, iy) is
    at (x0 + ix spacing, y0 + iy spacing)) and the per-particle ``surface`` flags.
    """
    x, y, vol, dx, kernel_ratio = _check_cloud(x, y, vol, dx, kernel_ratio)
    mesh_ratio = _check_positive("mesh_ratio", mesh_ratio)
    if mesh_ratio > 0.5:
        raise InputError(f"mesh_ratio must be <= 0.5 (mesh spacing <= dx/2), got {mesh_ratio}")
    det = _detect(x, y, vol, dx, kernel_ratio)
    phi, c, (mx0, my0, hm) = _fields(x, y, vol, dx, kernel_ratio, det, mesh_ratio)
    return {"phi": phi, "c": c, "x0": mx0, "y0": my0, "spacing": hm, "surface": det["surface"]}


def measure(x, y, vol, dx, kernel_ratio=4.0, mesh_ratio=MESH_RATIO):
    """Free-surface length estimates of one snapshot [physics.md §7].

    Returns a dict: ``L_F`` (phi = 0 contours), ``n_drops`` (closed contours enclosing fluid
    of at least MIN_DROP_AREA dx^2), ``n_fragments`` (smaller ones: spray of one to three
    particles, which no SPH resolution calls a drop),
    ``n_contours`` (all closed phi = 0 contours, holes included), ``n_pinholes`` (holes under
    PINHOLE_AREA dx^2 or narrower than PINHOLE_WIDTH dx, left out of L_F and L_shepard), ``L_shepard`` and
    ``n_drops_shepard`` (c = 1/2 contours), ``L_SPH`` (sum V_i delta_F,i), ``n_surface``
    (free-surface particles) and ``n_open`` (open contours left out; 0 unless the mesh is too small).
    """
    t0 = time.perf_counter()
    x, y, vol, dx, kernel_ratio = _check_cloud(x, y, vol, dx, kernel_ratio)
    mesh_ratio = _check_positive("mesh_ratio", mesh_ratio)
    if mesh_ratio > 0.5:
        raise InputError(f"mesh_ratio must be <= 0.5 (mesh spacing <= dx/2), got {mesh_ratio}")
    det = _detect(x, y, vol, dx, kernel_ratio)
    t1 = time.perf_counter()
    phi, c, (mx0, my0, hm) = _fields(x, y, vol, dx, kernel_ratio, det, mesh_ratio)
    t2 = time.perf_counter()
    lev, open_lev = contours(phi, 0.0, hm, (mx0, my0))
    she, open_she = contours(c, SHEPARD_LEVEL, hm, (mx0, my0))
    min_area = MIN_DROP_AREA * dx * dx
    pin_area, pin_width = pinhole_bounds(dx)
    L_F, n_drops, n_frag, L_drops, n_pin = _summary(lev, min_area, pin_area, pin_width)
    L_sh, n_sh, _, _, _ = _summary(she, min_area, pin_area, pin_width)
    t3 = time.perf_counter()
    log.debug("measure: %d particles, mesh %s; detection %.3fs, fields %.3fs, contours %.3fs",
              x.size, phi.shape, t1 - t0, t2 - t1, t3 - t2)
    return {
        "L_F": L_F, "L_F_drops": L_drops, "n_drops": n_drops, "n_fragments": n_frag,
        "n_contours": len(lev), "n_pinholes": n_pin,
        "L_shepard": L_sh, "n_drops_shepard": n_sh,
        "L_SPH": float(np.sum(vol * det["delta_F"])),
        "n_surface": int(np.count_nonzero(det["surface"])),
        "n_open": open_lev + open_she,
    }


def surface_length(x, y, dx, vol=None, kernel_ratio=4.0, method="levelset"):
    """Perimeter of a particle cloud: the phi = 0 contours ("levelset") or c = 1/2 ("shepard")."""
    if method not in METHODS:
        raise InputError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    m = measure(x, y, vol, dx, kernel_ratio)
    return m["L_F"] if method == "levelset" else m["L_shepard"]


# ---------------------------------------------------------------------------------------------
# the surface dataset of a run (interface.md)
# ---------------------------------------------------------------------------------------------
# scales of the surface-dataset variables (their units are "1": io.nondim)
LENGTH_UNITS = "R"


def _scene_constant(run, name):
    """A scene constant from the run's attributes, or from its scene_json; None when absent."""
    if name in run.attrs:
        return run.attrs[name]
    for key in ("scene_json", "config_json"):
        try:
            d = json.loads(run.attrs.get(key, "{}"))
        except (TypeError, ValueError):
            continue
        if isinstance(d, dict) and name in d:
            return d[name]
    return None


def _run_scalars(run):
    """dx, kernel_ratio, sigma and dE (with a note on where dE came from) of a run dataset."""
    dx = _scene_constant(run, "dx")
    if dx is None:
        raise InputError("the run dataset has no attribute dx (the lattice spacing)")
    dx = _check_positive("dx", dx)
    kr = _scene_constant(run, "kernel_ratio")
    kernel_ratio = 4.0 if kr is None else _check_positive("kernel_ratio", kr)
    sigma = _scene_constant(run, "sigma")
    if sigma is None:
        we = _scene_constant(run, "We")
        if we is None:
            raise InputError("the run dataset has neither attribute sigma nor We")
        sigma = sigma_from_we(float(we))
    sigma = float(sigma)
    if not (sigma >= 0.0 and math.isfinite(sigma)):
        raise InputError(f"sigma must be a finite number >= 0, got {sigma!r}")
    dE = _scene_constant(run, "dE")
    try:
        dE = None if dE is None else float(dE)
    except (TypeError, ValueError):
        raise InputError(f"the run's attribute dE must be a number, got {dE!r}") from None
    if dE is None:
        dE, note = 1.0, "absent from the run: dE = 1 used, gap is not normalised"
    elif not (dE > 0.0 and math.isfinite(dE)):
        # e.g. a scene run with We = inf, whose dE = 2 pi sigma (...) is 0
        dE, note = 1.0, f"the run's dE = {dE!r} is not positive: dE = 1 used, gap is not normalised"
    else:
        note = "from the run's scene constant dE"
    return dx, kernel_ratio, sigma, dE, note


def _good_snapshots(x, y, vol):
    """Number of leading snapshots whose positions and volumes are all finite (and positive)."""
    ok = np.all(np.isfinite(x), axis=1) & np.all(np.isfinite(y), axis=1)
    ok &= np.all(np.isfinite(vol), axis=1) & np.all(vol > 0.0, axis=1)
    bad = np.flatnonzero(~ok)
    return int(bad[0]) if bad.size else x.shape[0]


def _interp_w_sigma(run, t_snap):
    """W_sigma of the run at the snapshot times; NaN where the run's t series does not reach.

    W_sigma = int_0^t P_sigma dt is 0 at t = 0 by definition, so (0, 0) anchors the start when
    the series begins later (at the first step).
    """
    if "W_sigma" not in run.variables or "t" not in run.variables:
        return np.full(t_snap.shape, np.nan), "absent from the run"
    t = np.asarray(run["t"].values, dtype=float)
    ws = np.asarray(run["W_sigma"].values, dtype=float)
    keep = np.isfinite(t) & np.isfinite(ws)
    t, ws = t[keep], ws[keep]
    if t.size == 0:
        return np.full(t_snap.shape, np.nan), "the run's W_sigma series holds no finite value"
    order = np.argsort(t, kind="stable")
    t, ws = t[order], ws[order]
    if t[0] > 0.0:
        t, ws = np.concatenate(([0.0], t)), np.concatenate(([0.0], ws))
    tol = 1e-9 * max(1.0, abs(t[-1]))
    out = np.interp(t_snap, t, ws, left=np.nan, right=np.nan)
    out[(t_snap > t[-1]) & (t_snap <= t[-1] + tol)] = ws[-1]
    return out, "linear interpolation of the run's W_sigma(t) at t_snap"


def surface(run):
    """The surface dataset of a run (interface.md): one row per good snapshot.

    Variables on ``t_snap``: L_F, E_sigma = sigma L_F, L_SPH, L_shepard, n_drops, n_surface,
    W_sigma (interpolated from the run's t) and gap = ((E_sigma[0] - E_sigma) - W_sigma)/dE.
    Snapshots from the first one with a non-finite position or volume on (an unstable or running
    run's unused rows) are left out, and the attributes say so; a "complete" run with such a
    snapshot is bad input.
    """
    import xarray as xr

    for name in ("x", "y", "t_snap"):
        if name not in run.variables:
            raise InputError(f"the run dataset has no variable {name}")
    dx, kernel_ratio, sigma, dE, dE_note = _run_scalars(run)
    x = np.atleast_2d(np.asarray(run["x"].transpose("t_snap", "particle").values, dtype=float))
    y = np.atleast_2d(np.asarray(run["y"].transpose("t_snap", "particle").values, dtype=float))
    t_snap = np.asarray(run["t_snap"].values, dtype=float)
    if x.shape[0] == 0 or x.shape[1] == 0:
        raise InputError("the run dataset holds an empty snapshot (no snapshots or no particles)")
    if "m" in run.variables and "rho" in run.variables:
        m = np.asarray(run["m"].values, dtype=float)
        rho = np.asarray(run["rho"].transpose("t_snap", "particle").values, dtype=float)
        with np.errstate(divide="ignore", invalid="ignore"):
            vol = np.broadcast_to(m, rho.shape) / rho
        vol_note = "V = m/rho"
    else:
        vol = np.full(x.shape, dx * dx)
        vol_note = "the run has no m or rho: V = dx^2"
    n_good = _good_snapshots(x, y, vol)
    status = str(run.attrs.get("status", "complete"))
    if n_good < x.shape[0] and status == "complete":
        raise InputError(f"snapshot {n_good} (t_snap = {t_snap[n_good]:g}) of a run with status "
                         f"'complete' has non-finite positions or densities")
    if n_good == 0:
        raise InputError("the run has no snapshot with finite positions (its first one is not)")
    n_skip = x.shape[0] - n_good
    if n_skip:
        log.warning("run status %r: %d snapshot(s) from t_snap = %g on are past its last good state "
                    "and skipped", status, n_skip, t_snap[n_good])

    rows = []
    for k in range(n_good):   # one iteration per snapshot; the loops inside are numba
        rows.append(measure(x[k], y[k], vol[k], dx, kernel_ratio))
        log.info("snapshot %d/%d t = %g: L_F = %.6g, n_drops = %d", k + 1, n_good, t_snap[k],
                 rows[-1]["L_F"], rows[-1]["n_drops"])
    col = {key: np.array([r[key] for r in rows]) for key in rows[0]}
    ts = t_snap[:n_good]
    w_sigma, w_note = _interp_w_sigma(run, ts)
    E_sigma = sigma * col["L_F"]
    gap = ((E_sigma[0] - E_sigma) - w_sigma) / dE
    E_sigma_drops = sigma * col["L_F_drops"]
    gap_drops = ((E_sigma_drops[0] - E_sigma_drops) - w_sigma) / dE

    from .io import nondim

    def var(a, long_name, scale, **extra):
        return ("t_snap", np.asarray(a), nondim(long_name, scale, **extra))

    t_attrs = nondim("time of the snapshot", "R/U_ref")
    ds = xr.Dataset(
        {
            "L_F": var(col["L_F"], "free-surface length, phi = 0 contours of the level set",
                       LENGTH_UNITS),
            "E_sigma": var(E_sigma, "surface energy sigma L_F", ENERGY_UNITS),
            "L_F_drops": var(col["L_F_drops"], "free-surface length of the resolved drops (L_F "
                             f"without the spray pieces under {MIN_DROP_AREA:g} dx^2)", LENGTH_UNITS),
            "E_sigma_drops": var(E_sigma_drops, "surface energy of the resolved drops, sigma L_F_drops",
                                 ENERGY_UNITS),
            "gap_drops": var(gap_drops, "gap from E_sigma_drops: ((E_sigma_drops[0] - "
                             "E_sigma_drops) - W_sigma)/dE", "1"),
            "L_SPH": var(col["L_SPH"], "free-surface length sum_i V_i delta_F,i (SPH estimate)",
                         LENGTH_UNITS),
            "L_shepard": var(col["L_shepard"], "free-surface length, c = 1/2 contours of the "
                             "Shepard sum", LENGTH_UNITS),
            "n_drops": var(col["n_drops"].astype(np.int32), "number of closed phi = 0 contours "
                           f"enclosing fluid of at least {MIN_DROP_AREA:g} dx^2", "1"),
            "n_fragments": var(col["n_fragments"].astype(np.int32), "number of smaller closed "
                               f"phi = 0 contours enclosing fluid (under {MIN_DROP_AREA:g} dx^2: spray)", "1"),
            "n_drops_shepard": var(col["n_drops_shepard"].astype(np.int32), "number of closed "
                                   "c = 1/2 contours enclosing fluid", "1"),
            "n_surface": var(col["n_surface"].astype(np.int32), "number of free-surface particles",
                             "1"),
            "W_sigma": var(w_sigma, "work of the surface-tension force from t = 0, interpolated "
                           "from the run", ENERGY_UNITS, comment=w_note),
            "gap": var(gap, "surface-energy balance gap ((E_sigma[0] - E_sigma) - W_sigma)/dE",
                       "1"),
        },
        coords={"t_snap": ("t_snap", ts, t_attrs)},
    )
    ds.attrs.update(run.attrs)
    ds.attrs.update(
        title="rhodsph surface dataset: level-set free-surface length and surface energy",
        levelset_method=("Marrone et al. 2010 detection; phi = smoothed signed distance along the "
                         "normals + dx/2 on a mesh of spacing dx/2; marching squares "
                         "(rhodsph.levelset)"),
        levelset_mesh_ratio=MESH_RATIO, levelset_average_ratio=AVERAGE_RATIO,
        levelset_volume=vol_note, sigma_used=sigma, dE_used=dE, dE_note=dE_note,
        snapshots_in_run=int(x.shape[0]), snapshots_processed=int(n_good),
        snapshots_skipped=int(n_skip),
        snapshots_note=(f"run status {status!r}: the last {n_skip} snapshot(s), from t_snap = "
                        f"{t_snap[n_good]:g} on, are past the last good state (non-finite "
                        f"positions) and skipped" if n_skip else "all snapshots processed"),
    )
    if col["n_open"].any():
        ds.attrs["warning"] = "some contours were open (touching the mesh edge) and left out"
    return ds


def main_levelset(run_path, out_path):
    """``rhodsph levelset run.nc -o surface.nc``: read a run, compute its surface dataset, write it."""
    from . import io

    run = io.read(run_path)
    ds = surface(run)
    io.stamp(ds, ds.attrs["title"])
    return io.write(ds, out_path)
