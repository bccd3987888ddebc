"""First-hit ray casting of LiDAR scans against parts and the ground, vectorised with numpy.

A scan is a grid of rays: ``layers`` elevation angles by ``columns`` azimuth steps. The broad
phase finds, per part, the block of columns and layers its bounding volume can cover (exact
azimuth bounds from a box's eight corners, a bounding sphere otherwise), expands all blocks into
(ray, part) pairs without a Python loop, and the narrow phase intersects each pair exactly (slab
test for boxes, quadratic for cylinders and ellipsoids). The ground height field is sampled along
every ray and its first crossing refined by bisection and a final secant step. For each ray the
nearest entry over all candidates wins, so occlusion is exact; a ray that starts inside a part
does not see it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from volmap_ros.sim.ground import Ground
from volmap_ros.sim.parts import BOX, CYLINDER, ELLIPSOID, Parts

GROUND_PART = -1
_EPS = 1e-9
_CORNERS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)],
                    dtype=np.float64)


@dataclass
class ScanGrid:
    """The rays of one sensor's scan.

    Ray ``offset + column * layers + layer`` points at azimuth ``azimuth0 - column * step`` and
    elevation ``elevations[layer]`` in the sensor frame (columns sweep clockwise seen from above,
    layer 0 is the lowest).

    Attributes:
        offset: index of this scan's first ray in the batch.
        columns: number of azimuth steps W.
        elevations: (L,) ascending elevation angles (rad).
        azimuth0: azimuth of column 0 (rad).
        step: azimuth step (rad).
        min_range, max_range: range limits (m).
    """

    offset: int
    columns: int
    elevations: np.ndarray
    azimuth0: float
    step: float
    min_range: float
    max_range: float

    @property
    def layers(self) -> int:
        return int(self.elevations.shape[0])

    @property
    def size(self) -> int:
        return self.columns * self.layers

    def azimuths(self) -> np.ndarray:
        """(W,) azimuth of each column (rad)."""
        return self.azimuth0 - self.step * np.arange(self.columns)

    def directions(self) -> np.ndarray:
        """(W * L, 3) unit ray directions in the sensor frame, column-major (ray order)."""
        az = np.repeat(self.azimuths(), self.layers)
        el = np.tile(self.elevations, self.columns)
        cos_el = np.cos(el)
        return np.stack([cos_el * np.cos(az), cos_el * np.sin(az), np.sin(el)], axis=1)


def _wrap(angle: np.ndarray) -> np.ndarray:
    return (angle + np.pi) % (2 * np.pi) - np.pi


def broad_phase(parts: Parts, radius: np.ndarray, origin: np.ndarray, rotation: np.ndarray,
                grid: ScanGrid) -> tuple[np.ndarray, np.ndarray]:
    """Candidate (part, ray) pairs of one scan.

    Args:
        parts: P parts in the world frame; radius: (P,) their bounding radii.
        origin: (3,) sensor position, rotation: (3, 3) world_from_sensor rotation.
        grid: the scan.

    Returns:
        part index (M,) int64 into ``parts`` and ray index (M,) int64 (with ``grid.offset``).
    """
    empty = (np.zeros(0, np.int64), np.zeros(0, np.int64))
    if len(parts) == 0:
        return empty
    rel = parts.center - origin
    q = rel @ rotation
    dist = np.linalg.norm(q, axis=1)
    keep = (dist - radius <= grid.max_range) & (dist + radius >= grid.min_range)
    index = np.flatnonzero(keep)
    if index.size == 0:
        return empty
    q, dist, radius = q[index], dist[index], radius[index]
    dxy = np.hypot(q[:, 0], q[:, 1])
    az_c = np.arctan2(q[:, 1], q[:, 0])
    half_az = np.arcsin(np.clip(radius / np.maximum(dxy, _EPS), 0.0, 1.0))
    full_az = dxy <= radius
    lo, hi = az_c - half_az, az_c + half_az

    boxes = np.flatnonzero(parts.kind[index] == BOX)
    if boxes.size:
        part = index[boxes]
        half = parts.half[part]
        cos, sin = np.cos(parts.yaw[part]), np.sin(parts.yaw[part])
        local = _CORNERS[None] * half[:, None]                        # (B, 8, 3)
        wx = cos[:, None] * local[..., 0] - sin[:, None] * local[..., 1]
        wy = sin[:, None] * local[..., 0] + cos[:, None] * local[..., 1]
        world = np.stack([wx, wy, local[..., 2]], axis=2) + rel[part][:, None]
        corners = world @ rotation                                     # (B, 8, 3) sensor
        span = _wrap(np.arctan2(corners[..., 1], corners[..., 0]) - az_c[boxes, None])
        lo[boxes] = az_c[boxes] + span.min(axis=1)
        hi[boxes] = az_c[boxes] + span.max(axis=1)
        # Is the sensor's (possibly tilted) z axis near or inside the footprint? Then all columns.
        tilt = np.sqrt(max(0.0, 1.0 - rotation[2, 2] ** 2)) / max(rotation[2, 2], 0.1)
        margin = 0.5 + tilt * (half[:, 2] + np.abs(rel[part, 2]))
        ox = -(cos * rel[part, 0] + sin * rel[part, 1])
        oy = -(-sin * rel[part, 0] + cos * rel[part, 1])
        full_az[boxes] = ((np.abs(ox) <= half[:, 0] + margin)
                          & (np.abs(oy) <= half[:, 1] + margin))
    lo[full_az] = -np.inf
    hi[full_az] = np.inf

    el_c = np.arctan2(q[:, 2], dxy)
    half_el = np.arcsin(np.clip(radius / np.maximum(dist, _EPS), 0.0, 1.0))
    inside = dist <= radius
    el_lo = np.where(inside, -np.inf, el_c - half_el) - 1e-6
    el_hi = np.where(inside, np.inf, el_c + half_el) + 1e-6
    k_lo = np.searchsorted(grid.elevations, el_lo, side='left')
    k_hi = np.searchsorted(grid.elevations, el_hi, side='right') - 1

    # The interval as is and shifted by one turn each way (intervals crossing +-pi).
    shift = np.array([0.0, 2 * np.pi, -2 * np.pi])
    lo3 = lo[None] + shift[:, None]
    hi3 = hi[None] + shift[:, None]
    with np.errstate(invalid='ignore'):
        j_lo = np.ceil((grid.azimuth0 - hi3) / grid.step - 1e-6) - 1
        j_hi = np.floor((grid.azimuth0 - lo3) / grid.step + 1e-6) + 1
    j_lo = np.clip(np.nan_to_num(j_lo, nan=0, posinf=grid.columns, neginf=0), 0, grid.columns)
    j_hi = np.clip(np.nan_to_num(j_hi, nan=-1, posinf=grid.columns - 1, neginf=-1),
                   -1, grid.columns - 1)
    j_hi[1:, full_az] = -1   # a full circle needs no shifted copy
    nj = np.maximum(j_hi - j_lo + 1, 0).astype(np.int64)               # (3, P')
    nk = np.maximum(k_hi - k_lo + 1, 0).astype(np.int64)               # (P',)
    count = (nj * nk[None]).reshape(-1)
    entries = np.flatnonzero(count)
    if entries.size == 0:
        return empty
    count = count[entries]
    which = entries % index.size
    j0 = j_lo.reshape(-1)[entries].astype(np.int64)
    k0 = k_lo[which].astype(np.int64)
    nk_e = nk[which]
    total = int(count.sum())
    entry = np.repeat(np.arange(entries.size), count)
    local = np.arange(total) - np.repeat(np.cumsum(count) - count, count)
    column = j0[entry] + local // nk_e[entry]
    layer = k0[entry] + local % nk_e[entry]
    return index[which][entry], grid.offset + column * grid.layers + layer


def _slab(o: np.ndarray, d: np.ndarray, lo: np.ndarray, hi: np.ndarray
          ) -> tuple[np.ndarray, np.ndarray]:
    """Entry/exit t of rays o + t d (n, k) through the slabs lo <= x <= hi (n, k).

    A direction component of 0 is replaced by 1e-12 (keeping its sign), which gives +-1e12-ish
    slab distances: inside the slab an unbounded interval, outside an empty one.
    """
    inv = 1.0 / np.where(np.abs(d) < 1e-12, np.copysign(1e-12, d), d)
    t1 = (lo - o) * inv
    t2 = (hi - o) * inv
    return np.minimum(t1, t2).max(axis=1), np.maximum(t1, t2).min(axis=1)


def _to_local(o: np.ndarray, d: np.ndarray, center: np.ndarray, yaw: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
    """Rays (n, 3) into part frames rotated by ``yaw`` (n,) about z at ``center`` (n, 3)."""
    cos, sin = np.cos(yaw), np.sin(yaw)
    r = o - center
    lo = np.stack([cos * r[:, 0] + sin * r[:, 1], -sin * r[:, 0] + cos * r[:, 1], r[:, 2]], 1)
    ld = np.stack([cos * d[:, 0] + sin * d[:, 1], -sin * d[:, 0] + cos * d[:, 1], d[:, 2]], 1)
    return lo, ld


def intersect_boxes(o: np.ndarray, d: np.ndarray, center: np.ndarray, half: np.ndarray,
                    yaw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Entry and exit t of n rays (o, d: (n, 3)) with n yawed boxes; entry inf for a miss."""
    lo, ld = _to_local(o, d, center, yaw)
    near, far = _slab(lo, ld, -half, half)
    return np.where(near <= far, near, np.inf), far


def intersect_cylinders(o: np.ndarray, d: np.ndarray, center: np.ndarray, half: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray]:
    """Entry and exit t with n upright cylinders (radius half[:, 0], half height half[:, 2])."""
    rx, ry = o[:, 0] - center[:, 0], o[:, 1] - center[:, 1]
    a = d[:, 0] ** 2 + d[:, 1] ** 2
    b = rx * d[:, 0] + ry * d[:, 1]
    c = rx * rx + ry * ry - half[:, 0] ** 2
    disc = b * b - a * c
    vertical = a < 1e-12
    root = np.sqrt(np.maximum(disc, 0.0))
    safe_a = np.where(vertical, 1.0, a)
    t_in = np.where(vertical, np.where(c <= 0, -np.inf, np.inf), (-b - root) / safe_a)
    t_out = np.where(vertical, np.where(c <= 0, np.inf, -np.inf), (-b + root) / safe_a)
    miss = ~vertical & (disc < 0)
    near_z, far_z = _slab(o[:, 2:3], d[:, 2:3], center[:, 2:3] - half[:, 2:3],
                          center[:, 2:3] + half[:, 2:3])
    near = np.maximum(t_in, near_z)
    far = np.minimum(t_out, far_z)
    return np.where(~miss & (near <= far), near, np.inf), far


def intersect_ellipsoids(o: np.ndarray, d: np.ndarray, center: np.ndarray, radii: np.ndarray,
                         yaw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Entry and exit t with n yawed ellipsoids of semi-axes ``radii`` (n, 3)."""
    lo, ld = _to_local(o, d, center, yaw)
    lo = lo / radii
    ld = ld / radii
    a = (ld * ld).sum(axis=1)
    b = (lo * ld).sum(axis=1)
    c = (lo * lo).sum(axis=1) - 1.0
    disc = b * b - a * c
    root = np.sqrt(np.maximum(disc, 0.0))
    near = (-b - root) / a
    far = (-b + root) / a
    return np.where(disc >= 0, near, np.inf), far


def part_normals(parts: Parts, index: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Outward unit normals (n, 3) of parts ``index`` (n,) at surface points (n, 3)."""
    normal = np.zeros_like(points)
    kind = parts.kind[index]
    center = parts.center[index]
    half = parts.half[index]
    yaw = parts.yaw[index]
    cos, sin = np.cos(yaw), np.sin(yaw)
    r = points - center
    local = np.stack([cos * r[:, 0] + sin * r[:, 1], -sin * r[:, 0] + cos * r[:, 1], r[:, 2]], 1)
    scaled = local / half
    box = kind == BOX
    if box.any():
        axis = np.abs(scaled[box]).argmax(axis=1)
        n_local = np.zeros((int(box.sum()), 3))
        n_local[np.arange(axis.size), axis] = np.sign(scaled[box][np.arange(axis.size), axis])
        normal[box] = n_local
    cyl = kind == CYLINDER
    if cyl.any():
        s = scaled[cyl]
        cap = np.abs(s[:, 2]) >= np.hypot(s[:, 0], s[:, 1])
        n_local = np.where(cap[:, None], np.stack([0 * s[:, 2], 0 * s[:, 2], np.sign(s[:, 2])], 1),
                           np.stack([s[:, 0], s[:, 1], 0 * s[:, 2]], 1))
        normal[cyl] = n_local
    ell = kind == ELLIPSOID
    if ell.any():
        normal[ell] = scaled[ell] / half[ell]
    world = np.stack([cos * normal[:, 0] - sin * normal[:, 1],
                      sin * normal[:, 0] + cos * normal[:, 1], normal[:, 2]], axis=1)
    norm = np.linalg.norm(world, axis=1, keepdims=True)
    return world / np.maximum(norm, _EPS)


def intersect_ground(o: np.ndarray, d: np.ndarray, t_lo: np.ndarray, t_hi: np.ndarray,
                     ground: Ground, step: float = 8.0, substeps: int = 8,
                     iterations: int = 12) -> np.ndarray:
    """First crossing t of rays (n, 3) with the ground within [t_lo, t_hi] (n,); inf if none.

    The height above ground f(t) is sampled (in float32) every ``step`` metres or less along each
    ray. Between two samples the smooth part of the ground can rise above the straight line
    through them by at most curvature * step^2 / 8 (plus slope * step / 4 at the ridge where the
    sidewalk's slope ends), so every interval before the first sign
    change whose ends come that close to the ground is sampled again ``substeps`` times finer
    (a grazing ray that touches a bump and comes out again is caught). The first sign change is
    then refined (in float64) by ``iterations`` bisections and a final secant step. The curb is
    a step the rays from the road cross once, rising.
    """
    n = o.shape[0]
    result = np.full(n, np.inf)
    if n == 0:
        return result
    samples = int(np.ceil(float((t_hi - t_lo).max()) / step)) + 1
    frac = np.linspace(0.0, 1.0, samples, dtype=np.float32)
    span = (t_hi - t_lo).astype(np.float32)
    t = t_lo.astype(np.float32)[:, None] + span[:, None] * frac[None]       # (n, K)
    o32 = o.astype(np.float32)
    d32 = d.astype(np.float32)

    def height_above(oo: np.ndarray, dd: np.ndarray, tt: np.ndarray) -> np.ndarray:
        return (oo[:, 2:3] + tt * dd[:, 2:3]
                - ground.height(oo[:, 0:1] + tt * dd[:, 0:1], oo[:, 1:2] + tt * dd[:, 1:2]))

    f = height_above(o32, d32, t)
    below = f <= 0
    crossed = below.any(axis=1)
    first = np.where(crossed, below.argmax(axis=1), samples)      # index of the first sample below
    crossed &= first > 0                                            # (a start below: no hit)
    a = np.where(crossed, t[np.arange(n), np.maximum(first - 1, 0)], np.inf)
    b = np.where(crossed, t[np.arange(n), np.minimum(first, samples - 1)], np.inf)

    # Intervals before the first crossing that come close enough to hide a dip.
    interval_step = span / max(samples - 1, 1)
    length = interval_step.astype(np.float64)
    dip = (ground.curvature_bound() * length ** 2 / 8 + ground.sidewalk_slope * length / 4
           + 1e-3)   # the sidewalk's slope ends in a ridge: a kink of that slope
    close = np.minimum(f[:, :-1], f[:, 1:]) < dip[:, None]
    before = np.arange(samples - 1)[None] < (first - 1)[:, None]
    ray, k = np.nonzero(close & before & (first > 0)[:, None])
    if ray.size:
        sub = np.linspace(0.0, 1.0, substeps + 1, dtype=np.float32)[1:]
        ts = t[ray, k][:, None] + interval_step[ray][:, None] * sub[None]      # (m, S)
        fs = height_above(o32[ray], d32[ray], ts)
        hit = fs <= 0
        any_hit = hit.any(axis=1)
        j = hit.argmax(axis=1)
        rows = np.flatnonzero(any_hit)        # sorted by (ray, k): the first per ray is earliest
        if rows.size:
            rays, first_row = np.unique(ray[rows], return_index=True)
            pick = rows[first_row]
            jj = j[pick]
            a[rays] = np.where(jj > 0, ts[pick, np.maximum(jj - 1, 0)], t[ray[pick], k[pick]])
            b[rays] = ts[pick, jj]
            crossed[rays] = True
    rows = np.flatnonzero(crossed)
    if rows.size == 0:
        return result
    a = a[rows].astype(np.float64)
    b = b[rows].astype(np.float64)
    oo, dd = o[rows], d[rows]

    def above(tt: np.ndarray) -> np.ndarray:
        return oo[:, 2] + tt * dd[:, 2] - ground.height(oo[:, 0] + tt * dd[:, 0],
                                                        oo[:, 1] + tt * dd[:, 1])

    fa, fb = above(a), above(b)
    for _ in range(iterations):
        mid = (a + b) / 2
        fm = above(mid)
        lower = fm > 0
        a = np.where(lower, mid, a)
        fa = np.where(lower, fm, fa)
        b = np.where(lower, b, mid)
        fb = np.where(lower, fb, fm)
    denom = fa - fb
    safe = np.abs(denom) > 1e-12
    root = np.where(safe, a + (b - a) * fa / np.where(safe, denom, 1.0), b)
    result[rows] = np.clip(root, a, b)
    return result


def ground_normals(ground: Ground, points: np.ndarray) -> np.ndarray:
    """Upward unit normals (n, 3) of the ground at points (n, 3)."""
    gx, gy = ground.gradient(points[:, 0], points[:, 1])
    normal = np.stack([-gx, -gy, np.ones_like(gx)], axis=1)
    return normal / np.linalg.norm(normal, axis=1, keepdims=True)


@dataclass
class Hits:
    """First hits of a batch of N rays.

    Attributes:
        t: (N,) range along the ray (m), inf where nothing was hit within range.
        part: (N,) int64 index of the part hit, GROUND_PART for the ground, -2 for none.
        porous: (N,) bool hit inside a porous part.
    """

    t: np.ndarray
    part: np.ndarray
    porous: np.ndarray


def cast(parts: Parts, part_sensor_offsets: np.ndarray, origins: np.ndarray,
         rotations: np.ndarray, grids: list[ScanGrid], directions: np.ndarray,
         ground: Ground | None, rng: np.random.Generator,
         ray_offsets: np.ndarray | None = None) -> Hits:
    """First hits of every ray of every scan.

    Args:
        parts: the parts seen by all scans, scan s owning rows
            ``part_sensor_offsets[s]:part_sensor_offsets[s + 1]`` (its scene at its own time).
        part_sensor_offsets: (S + 1,) row offsets.
        origins: (S, 3) sensor positions; rotations: (S, 3, 3) world_from_sensor.
        grids: S scans, their rays numbered consecutively.
        directions: (N, 3) world unit direction of every ray.
        ground: the ground height field, or None for no ground.
        rng: draws the depth of returns inside porous parts.
        ray_offsets: None, or (N, 3) world offset of each ray's emitter from its sensor's
            origin (a real HDL-64E's lasers sit above it); the broad phase then grows every part
            by the largest offset, so it still finds all candidates.
    """
    n_rays = directions.shape[0]
    ray_sensor = np.concatenate([np.full(g.size, s, np.int64) for s, g in enumerate(grids)])
    ray_origin = origins[ray_sensor]
    grow = 0.0
    if ray_offsets is not None:
        ray_origin = ray_origin + ray_offsets
        grow = float(np.linalg.norm(ray_offsets, axis=1).max(initial=0.0))
    t_lo = np.concatenate([np.full(g.size, g.min_range) for g in grids])
    t_hi = np.concatenate([np.full(g.size, g.max_range) for g in grids])
    radius = parts.bounding_radius()
    broad_parts = parts
    if grow > 0:
        radius = radius + grow
        broad_parts = Parts(parts.kind, parts.center, parts.half + grow, parts.yaw,
                            parts.reflectivity, parts.porosity, parts.label, parts.instance,
                            parts.owner)
    pair_part, pair_ray = [], []
    for s, grid in enumerate(grids):
        rows = slice(part_sensor_offsets[s], part_sensor_offsets[s + 1])
        p, r = broad_phase(broad_parts.select(rows), radius[rows], origins[s], rotations[s],
                           grid)
        pair_part.append(p + part_sensor_offsets[s])
        pair_ray.append(r)
    pair_part = np.concatenate(pair_part)
    pair_ray = np.concatenate(pair_ray)

    cand_ray, cand_t, cand_part, cand_porous = [], [], [], []
    kind = parts.kind[pair_part]
    for part_kind in (BOX, CYLINDER, ELLIPSOID):
        sel = np.flatnonzero(kind == part_kind)
        if sel.size == 0:
            continue
        p, r = pair_part[sel], pair_ray[sel]
        o, d = ray_origin[r], directions[r]
        if part_kind == BOX:
            near, far = intersect_boxes(o, d, parts.center[p], parts.half[p], parts.yaw[p])
        elif part_kind == CYLINDER:
            near, far = intersect_cylinders(o, d, parts.center[p], parts.half[p])
        else:
            near, far = intersect_ellipsoids(o, d, parts.center[p], parts.half[p], parts.yaw[p])
        hit = np.isfinite(near) & (near > 1e-6) & (near <= t_hi[r])
        idx = np.flatnonzero(hit)
        p, r, near, far = p[idx], r[idx], near[idx], far[idx]
        porosity = parts.porosity[p]
        porous = porosity > 0
        if porous.any():
            depth = near[porous] + rng.exponential(1.0, int(porous.sum())) * porosity[porous]
            through = depth > far[porous]
            near[porous] = np.where(through, np.inf, depth)
        cand_ray.append(r)
        cand_t.append(near)
        cand_part.append(p)
        cand_porous.append(porous)
    if ground is not None:
        t_ground = intersect_ground(ray_origin, directions, t_lo, t_hi, ground)
        rows = np.flatnonzero(np.isfinite(t_ground))
        cand_ray.append(rows)
        cand_t.append(t_ground[rows])
        cand_part.append(np.full(rows.size, GROUND_PART, np.int64))
        cand_porous.append(np.zeros(rows.size, bool))

    best_t = np.full(n_rays, np.inf)
    best_part = np.full(n_rays, -2, np.int64)
    porous = np.zeros(n_rays, bool)
    if cand_ray:
        ray = np.concatenate(cand_ray)
        t = np.concatenate(cand_t)
        np.minimum.at(best_t, ray, t)
        win = np.flatnonzero((t == best_t[ray]) & np.isfinite(t))
        best_part[ray[win]] = np.concatenate(cand_part)[win]
        porous[ray[win]] = np.concatenate(cand_porous)[win]
    return Hits(best_t, best_part, porous)
