"""Particle generators for setting up beds: a cubic lattice in a box, and a random non-overlapping fill of
a box with a size distribution up to a target solid fraction.

The random fill is random sequential addition (RSA): spheres are placed largest first at uniformly random
positions, each position accepted when it overlaps no sphere placed before (a linked-cell grid makes each
test O(1)). RSA jams near a solid fraction of 0.38 for equal spheres in 3D and 0.55 for equal discs in 2D
(Torquato, *Random Heterogeneous Materials*, 2002); denser beds are made by letting a fill settle.
All lengths in metres.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit
from numpy.typing import NDArray

from .errors import InputError

__all__ = ["DISTRIBUTIONS", "diameter_distribution", "fill_particles", "lattice", "random_diameters", "random_fill"]

DISTRIBUTIONS = ("uniform", "normal", "lognormal")


def lattice(box_min, box_max, spacing: float, radius: float, dimension: int = 3) -> NDArray[np.float64]:
    """Centres (n, 3) of a simple cubic lattice of pitch ``spacing`` [m] filling the box with spheres of
    ``radius`` [m] that lie wholly inside it (z = 0 in 2D), sorted by x, then y, then z."""
    lo = np.asarray(box_min, float) + radius
    hi = np.asarray(box_max, float) - radius
    axes = [lo[k] + spacing * np.arange(int(math.floor((hi[k] - lo[k]) / spacing + 1e-9)) + 1) if hi[k] >= lo[k]
            else np.zeros(0) for k in range(dimension)]
    if dimension == 2:
        axes.append(np.zeros(1))
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    return grid.reshape(-1, 3)


class Diameters(NamedTuple):
    """A distribution of diameters [m]: by diameter, uniform on ``bounds``, or normal or log-normal with this
    ``mean`` and standard deviation ``std``, redrawn outside ``bounds`` (smallest, largest)."""

    distribution: str
    mean: float
    std: float
    bounds: tuple[float, float]


def random_diameters(diameters: Diameters, rng: np.random.Generator, *, volume: float | None = None,
                     count: int | None = None, dimension: int = 3) -> NDArray[np.float64]:
    """Diameters [m] drawn from ``diameters``: ``count`` of them, or as many as make a solid volume (area in 2D)
    of ``volume`` [m^3 or m^2]."""
    distribution, mean, std, (lo, hi) = diameters
    if distribution == "lognormal":
        sigma = math.sqrt(math.log(1.0 + (std / mean) ** 2))
        mu = math.log(mean) - 0.5 * sigma**2
    drawn = np.zeros(0)
    while True:
        if count is not None:
            if drawn.size >= count:
                return drawn[:count]
            block = 2 * (count - drawn.size) + 64
        else:
            if volume is None:
                raise TypeError("random_diameters() needs count or volume")
            filled = np.cumsum(_solid(drawn, dimension))
            if filled.size and filled[-1] >= volume:
                return drawn[:int(np.searchsorted(filled, volume)) + 1]
            block = int(2 * volume / _solid(mean, dimension)) + 64
        if distribution == "uniform":
            d = rng.uniform(lo, hi, block)
        elif distribution == "normal":
            d = rng.normal(mean, std, block)
        else:
            d = rng.lognormal(mu, sigma, block)
        drawn = np.concatenate([drawn, d[(d >= lo) & (d <= hi)]])


def _solid(diameter, dimension: int):
    return math.pi / 6.0 * diameter**3 if dimension == 3 else math.pi / 4.0 * diameter**2


def random_fill(box_min, box_max, diameters: NDArray[np.float64], dimension: int, seed: int,
                attempts: int = 2000, obstacles: tuple[NDArray, NDArray] | None = None,
                partial: bool = False) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Place spheres of the given diameters [m] without overlap, wholly inside the box and clear of the
    ``obstacles`` (centres (m, 3), radii (m,): spheres already there); returns (centres (n, 3), radii (n,))
    largest first. When a sphere finds no room in ``attempts`` tries: with ``partial`` the ones placed so
    far are returned, otherwise ValueError says how many found room."""
    radii = np.sort(np.asarray(diameters, float))[::-1] * 0.5
    lo = np.asarray(box_min, float)
    hi = np.asarray(box_max, float)
    if radii.size and np.any(hi[:dimension] - lo[:dimension] < 2.0 * radii[0]):
        raise ValueError("the box is narrower than the largest sphere")
    fixed_x, fixed_r = (np.zeros((0, 3)), np.zeros(0)) if obstacles is None else obstacles
    if len(fixed_r) and len(radii):
        # only the obstacles that can touch a sphere in the box matter
        reach = radii[0] + fixed_r
        near = np.all((fixed_x[:, :dimension] > lo[:dimension] - reach[:, None])
                      & (fixed_x[:, :dimension] < hi[:dimension] + reach[:, None]), axis=1)
        fixed_x, fixed_r = fixed_x[near], fixed_r[near]
    placed, centres = _rsa(lo, hi, radii, np.ascontiguousarray(fixed_x, dtype=np.float64),
                           np.ascontiguousarray(fixed_r, dtype=np.float64), dimension, seed, attempts)
    if placed < radii.size and not partial:
        raise ValueError(f"only {placed} of {radii.size} spheres found room")
    return centres[:placed], radii[:placed]


@njit(cache=True, error_model="numpy")
def _rsa(lo, hi, radii, fixed_x, fixed_r, dimension, seed, attempts):
    """Random sequential addition on a linked-cell grid (cell = largest diameter, obstacles included).
    Returns (number placed, centres (n, 3)); stops at the first sphere that finds no room."""
    np.random.seed(seed)
    n = radii.shape[0]
    m = fixed_r.shape[0]
    centres = np.zeros((n, 3))
    if n == 0:
        return 0, centres
    largest = radii[0]
    for q in range(m):
        largest = max(largest, fixed_r[q])
    cell = 2.0 * largest
    dims = np.ones(3, np.int64)
    for k in range(dimension):
        dims[k] = max(1, int((hi[k] - lo[k]) / cell))
    # every sphere, obstacles first (0..m-1), then the placed ones (m..)
    all_x = np.zeros((m + n, 3))
    all_r = np.zeros(m + n)
    head = -np.ones(dims[0] * dims[1] * dims[2], np.int64)
    nxt = -np.ones(m + n, np.int64)
    index = np.zeros(3, np.int64)
    for q in range(m + n):
        if q < m:
            for k in range(3):
                all_x[q, k] = fixed_x[q, k]
            all_r[q] = fixed_r[q]
        else:
            p = q - m
            r = radii[p]
            found = False
            for _ in range(attempts):
                for k in range(dimension):
                    all_x[q, k] = lo[k] + r + (hi[k] - lo[k] - 2.0 * r) * np.random.random()
                _cell_index(all_x[q], lo, hi, dims, dimension, index)
                free = True
                for ax in range(max(index[0] - 1, 0), min(index[0] + 2, dims[0])):
                    for ay in range(max(index[1] - 1, 0), min(index[1] + 2, dims[1])):
                        for az in range(max(index[2] - 1, 0), min(index[2] + 2, dims[2])):
                            other = head[(ax * dims[1] + ay) * dims[2] + az]
                            while other >= 0 and free:
                                d2 = 0.0
                                for k in range(3):
                                    d = all_x[q, k] - all_x[other, k]
                                    d2 += d * d
                                if d2 < (r + all_r[other]) ** 2:
                                    free = False
                                other = nxt[other]
                if free:
                    found = True
                    break
            if not found:
                return p, centres
            all_r[q] = r
            for k in range(3):
                centres[p, k] = all_x[q, k]
        _cell_index(all_x[q], lo, hi, dims, dimension, index)
        c = (index[0] * dims[1] + index[1]) * dims[2] + index[2]
        nxt[q] = head[c]
        head[c] = q
    return n, centres


@njit(cache=True, error_model="numpy")
def _cell_index(x, lo, hi, dims, dimension, index):
    """Grid cell of the point x (clamped to the grid: obstacles may lie just outside the box)."""
    for k in range(3):
        index[k] = 0
    for k in range(dimension):
        index[k] = min(dims[k] - 1, max(0, int((x[k] - lo[k]) / (hi[k] - lo[k]) * dims[k])))


def diameter_distribution(table: dict, path: str) -> Diameters:
    """The diameters of the diameter keys of a ``[[fill]]`` or ``[[inlet]]`` table; errors name the key under
    ``path``."""
    mean = table["diameter"]
    if mean is None:
        raise InputError("needs the mean diameter [m]", key=f"{path}.diameter")
    distribution = table["diameter_distribution"]
    std = table["diameter_std"]
    if distribution != "uniform" and std <= 0.0:
        raise InputError(f"a {distribution} distribution needs diameter_std > 0 [m]", key=f"{path}.diameter_std")
    # default bounds: a uniform distribution of this standard deviation, or three deviations either side
    spread = math.sqrt(3.0) * std if distribution == "uniform" else 3.0 * std
    d_min = table["diameter_min"] if table["diameter_min"] is not None else max(mean - spread, 0.1 * mean)
    d_max = table["diameter_max"] if table["diameter_max"] is not None else mean + spread
    if not 0.0 < d_min <= mean <= d_max:
        raise InputError(f"need 0 < diameter_min <= diameter <= diameter_max, got {d_min!r}, {mean!r}, {d_max!r}",
                         key=f"{path}.diameter_min")
    return Diameters(distribution, mean, std, (d_min, d_max))


def fill_particles(fill: dict, path: str, dimension: int) -> tuple[NDArray, NDArray]:
    """Centres and radii of one ``[[fill]]`` table (validated keys of :data:`graindem.scenario.SCHEMA`);
    errors name the key under ``path``."""
    lo, hi = np.asarray(fill["box_min"], float), np.asarray(fill["box_max"], float)
    if np.any(hi[:dimension] <= lo[:dimension]):
        raise InputError("box_max must exceed box_min in every direction", key=f"{path}.box_max")
    if fill["kind"] == "lattice":
        if fill["radius"] is None:
            raise InputError("a lattice needs the particles' radius [m]", key=f"{path}.radius")
        spacing = fill["spacing"] if fill["spacing"] is not None else 2.0 * fill["radius"]
        if spacing < 2.0 * fill["radius"]:
            raise InputError(f"{spacing!r} m is less than a diameter: the spheres would overlap",
                             key=f"{path}.spacing")
        centres = lattice(lo, hi, spacing, fill["radius"], dimension)
        if not len(centres):
            raise InputError("the box holds no sphere of this radius", key=f"{path}.box_max")
        return centres, np.full(len(centres), fill["radius"])
    diameters = diameter_distribution(fill, path)
    box = float(np.prod(hi[:dimension] - lo[:dimension]))
    rng = np.random.default_rng(fill["seed"])
    if (fill["solid_fraction"] is None) == (fill["count"] is None):
        raise InputError("give one of solid_fraction or count", key=f"{path}.solid_fraction")
    volume = None if fill["solid_fraction"] is None else fill["solid_fraction"] * box
    d = random_diameters(diameters, rng, volume=volume, count=fill["count"], dimension=dimension)
    try:
        return random_fill(lo, hi, d, dimension, fill["seed"])
    except ValueError as exc:
        reached = float(np.sum(_solid(d, dimension))) / box
        raise InputError(f"cannot place the spheres without overlap ({exc}; asked for a solid fraction of "
                         f"{reached:.3f}): random sequential addition jams near 0.38 in 3D and 0.55 in 2D. "
                         "Ask for less and let the bed settle under gravity, or enlarge the box",
                         key=f"{path}.solid_fraction" if fill["count"] is None else f"{path}.count") from None
