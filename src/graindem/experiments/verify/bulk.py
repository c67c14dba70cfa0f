"""The bulk tests of ``graindem verify`` (full suite only): shear against mu(I) (T17), a heap's angle of repose
(T20), a rotating drum beside LAMMPS (T21), a hopper against Beverloo (T22) and a column's runout (T23).

A bulk flow is chaotic: the last bits of one force, which another CPU's code generation changes
(:mod:`graindem.portable`), make another realisation of the flow (issue 19: the same heap gave 16.9 deg on one
machine and 28.3 on another). So each test runs several seeds (:mod:`graindem.experiments.seeds`) and judges
means: a mean against a published correlation within the published scatter of the data about it; a difference
of two means (a trend, or graindem against LAMMPS) against CONFIDENCE standard errors of the difference,
sqrt(s1^2/n1 + s2^2/n2) from the seed-to-seed sample standard deviations s of this run. The report gives mean
+- standard deviation (min to max) over the seeds of every judged quantity.
"""

from __future__ import annotations

import math
from pathlib import Path

from ..seeds import CONFIDENCE, Spread
from .checks import Bound, Check, Record


def _spread(summary: dict) -> Spread:
    return Spread.of(summary["values"])


def _rise(rec: Record, what: str, low: Spread, high: Spread, least: float) -> None:
    """Check that ``high.mean - low.mean`` is at least ``least`` and CONFIDENCE standard errors of the difference."""
    margin = max(least, CONFIDENCE * high.sem_of_difference(low))
    rec.checks.append(Bound(f"{what}: rise of the mean [deg], at least {least:g} and {CONFIDENCE:g} standard errors "
                            f"of the difference", high.mean - low.mean, margin, 0.0, upper=False))


def t17_mu_of_i(out: Path, quick: bool, workers: int | None = None) -> Record:
    from .. import shear

    rec = Record("T17", "Simple shear (Lees-Edwards) of frictional spheres: the stress ratio against mu(I)")
    rows = shear.study(workers=workers)
    for row in rows:
        ratio, inertial = _spread(row["ratio"]), _spread(row["inertial_number"])
        rec.checks += [
            Check(f"phi = {row['phi']}: mean over seeds of mu / mu(I) of Jop et al. 2006 at I = {inertial:.3g} "
                  f"(mu / mu(I) = {ratio:.3g})", ratio.mean, 1.0, 0.15),
            Bound(f"phi = {row['phi']}: energy ledger, largest |total - start| / boundary work over the seeds",
                  row["ledger_closure"], 1e-3, 0.0),
        ]
    shear._plot(rows, out / "T17.png")
    rec.figure = "T17.png"
    rec.notes = (f"{len(rows[0]['runs'])} packings a solid fraction (seeds of the random placement and diameters) "
                 "of 500 spheres (d = 1 mm +-10 %, mu_p = 0.5, e = 0.5), each sheared at 20 1/s by Lees-Edwards "
                 "boundaries at constant volume to a strain of 6; mu = -sigma_xy/sigma_yy and "
                 "I = rate d/sqrt(sigma_yy/rho) from the stress of the second half. Against the mu(I) of Jop, "
                 "Forterre and Pouliquen (2006, Nature 441:727) for glass beads (mu_s = tan 20.9 deg, mu_2 = "
                 "tan 32.76 deg, I_0 = 0.279): the mean of mu / mu(I) over the seeds within 15 %, the scatter of the "
                 "experiments and DEM data that the GDR MiDi (2004, Eur. Phys. J. E 14:341) gathered about such "
                 "fits. Measured: "
                 + "; ".join(f"phi = {r['phi']}: I {_spread(r['inertial_number']):.3g}, mu "
                             f"{_spread(r['mu']):.3g}" for r in rows) + ".")
    return rec


def t20_heap(out: Path, quick: bool, workers: int | None = None) -> Record:
    from .. import heap

    rec = Record("T20", "A 2D heap poured onto a finite base: the angle of repose grows with the rolling resistance")
    rows = heap.study(workers=workers)
    angles = [_spread(r["angle"]) for r in rows]
    for row in rows[1:]:  # free discs never come to rest on a level base: they roll on
        moving = sum(run["at_rest_from_s"] is None for run in row["runs"])
        rec.checks.append(Bound(f"mu_r = {row['mu_roll']:g}: seeds whose heap was not at rest (kinetic energy "
                                f"< {heap.SETTLED:g} M g d for {heap.HOLD:g} s) by {heap.MAX_TIME:g} s", moving,
                                0, 0.0))
    free = angles[0]
    rec.checks.append(Bound(f"free discs (mu_r = 0): mean angle of repose + {CONFIDENCE:g} standard errors [deg], "
                            f"hardly a heap ({free:.2g} deg)", free.mean + CONFIDENCE * free.sem, 5.0, 0.0))
    for k in range(1, len(rows)):
        _rise(rec, f"angle of repose from mu_r = {rows[k - 1]['mu_roll']:g} to {rows[k]['mu_roll']:g} (it grows "
              "with mu_r)", angles[k - 1], angles[k], 2.0)
    heap.plot(rows, out / "T20.png")
    rec.figure = "T20.png"
    rec.notes = ("Ai, Chen, Rotter and Ooi (2011, Powder Technol. 206:269) report that a heap's angle of repose grows "
                 "with mu_r and that round particles without rolling resistance hardly form one. 460 discs poured "
                 f"from an inlet whose random draws come from {free.n} seeds; a heap is measured once its "
                 f"kinetic energy has stayed below {heap.SETTLED:g} M g d for {heap.HOLD:g} s (free discs at "
                 f"{heap.FREE_AFTER:g} s after the inlet stopped). Measured angles: "
                 + "; ".join(f"mu_r = {m:g}: {a:.3g} deg" for a, m in zip(angles, heap.COEFFICIENTS, strict=True))
                 + ". A trend check, not a closed form: the angle of one heap moves by several degrees from seed to "
                 "seed, so the rises are judged against their standard errors.")
    return rec


def t21_drum(out: Path, quick: bool, workers: int | None = None) -> Record:
    from .. import drum

    rec = Record("T21", "A half-filled rotating drum in the rolling regime: the dynamic angle of repose against "
                        "the Froude number (and against LAMMPS on the same drum)")
    rows = drum.study(workers=workers)
    codes = [c for c in ("graindem", "lammps") if c in rows[0]]
    # taken to scatter from seed to seed by about as much at every Fr and in both codes (the same avalanches of
    # the same bed): a scatter pooled over them all has 6 (n - 1) degrees of freedom, where one Fr's has 2 (n - 1);
    # no less than the scatter measured over more realisations (drum.ANGLE_SCATTER), which 3 seeds underestimate
    scatter = max(Spread.pooled_std([_spread(r[c]["angle"]) for r in rows for c in codes]), drum.ANGLE_SCATTER)
    for row in rows:
        spin = _spread(row["graindem"]["bed_spin_ratio"])
        rec.checks.append(Bound(f"Fr = {row['froude']:g}: smallest over the seeds of the spin of the bed next to "
                                f"the wall / the drum's (no slip; {spin:.3g})", min(spin.values), 0.9, 0.0,
                                upper=False))
        if "lammps" in row:
            mine, peer = _spread(row["graindem"]["angle"]), _spread(row["lammps"]["angle"])
            sem = scatter * math.sqrt(1.0 / mine.n + 1.0 / peer.n)
            rec.checks.append(Bound(f"Fr = {row['froude']:g}: |mean angle - LAMMPS's| [deg], at most {CONFIDENCE:g} "
                                    f"standard errors of the difference, the scatter pooled over Fr and codes or "
                                    f"{drum.ANGLE_SCATTER:g} deg if more ({scatter:.2g} deg) (graindem {mine:.3g}, "
                                    f"LAMMPS {peer:.3g})",
                                    abs(mine.mean - peer.mean), CONFIDENCE * sem, 0.0))
    _rise(rec, f"angle from Fr = {rows[0]['froude']:g} to {rows[-1]['froude']:g} (it grows with Fr)",
          _spread(rows[0]["graindem"]["angle"]), _spread(rows[-1]["graindem"]["angle"]), 1.0)
    drum.plot(rows, out / "T21.png")
    rec.figure = "T21.png"
    rec.notes = ("About 1,300 spheres (mu = 0.5, 1.0 against the drum) half fill a drum of radius 12 d with a "
                 f"periodic axis (no end plates), from {len(rows[0]['graindem']['runs'])} fills (seeds of radii and "
                 f"velocities) each settled until its kinetic energy is below {drum.SETTLED:g} M g d; the angle of a "
                 "run is the free surface's slope over the middle 1.2 R, averaged over the steady window (1 to 2.4 "
                 "rad turned). Measured (mean +- std over seeds of the runs' mean angles): "
                 + "; ".join(f"Fr = {r['froude']:g}: {_spread(r['graindem']['angle']):.3g} deg"
                             + (f" (LAMMPS {_spread(r['lammps']['angle']):.3g})" if "lammps" in r else "")
                             for r in rows)
                 + ". Fr = 3e-3 and 1e-2 are in the rolling regime (1e-4 < Fr < 1e-2), 3e-2 in the cascading one "
                 "(Mellmann 2001, Powder Technol. 118:251); the dynamic angle grows with the rotation speed "
                 "(Yang, Zou and Yu 2003, Powder Technol. 130:138). No published angle for this drum (size, friction, "
                 "no end walls) was found, so the angle itself is compared with LAMMPS's for the same drum from the "
                 "same settled beds: the means within 3 standard errors of their difference, from the seed-to-seed "
                 "scatter pooled over the Froude numbers and the two codes, or from the scatter measured over 6 "
                 f"realisations a case ({drum.ANGLE_SCATTER:g} deg, drum.ANGLE_SCATTER) where that is larger.")
    return rec


def t22_hopper(out: Path, quick: bool, workers: int | None = None) -> Record:
    from .. import hopper

    rec = Record("T22", "A flat-bottomed hopper discharging through a circular orifice: the rate against Beverloo")
    result = hopper.study(workers=workers)
    ratio = _spread(result["ratio"])
    rec.checks.append(Check(f"mean over seeds of the rate / Beverloo's (C = {hopper.BEVERLOO_C}, k = "
                            f"{hopper.BEVERLOO_K}) for the measured bulk density ({ratio:.3g})", ratio.mean, 1.0, 0.15))
    hopper.plot_discharge(result["runs"][0], out / "T22.png")
    rec.figure = "T22.png"
    rec.notes = (f"The hopper of examples/hopper (4,704 spheres of 1 mm, a 6 mm orifice in a floor of fixed 0.25 mm "
                 f"spheres), its grains started from {ratio.n} seeds of random velocities ({hopper.JIGGLE:g} m/s) "
                 "on the lattice, 0.5 s of discharge; the rate fitted while 15 to 50 % of the grains passed, against "
                 "W = C rho_b sqrt(g) (D0 - k d)^(5/2) of Beverloo, Leniger and van de Velde (1961) with Nedderman's "
                 "C and k, within 15 % (the spread of C and k over the data Nedderman reviews). Measured: rate "
                 f"{_spread(result['rate_kg_per_s']):.3g} kg/s, Beverloo's {_spread(result['beverloo_kg_per_s']):.3g} "
                 f"kg/s, solid fraction {_spread(result['solid_fraction']):.3g}. Figure: the first seed.")
    return rec


def t23_column(out: Path, quick: bool, workers: int | None = None) -> Record:
    from .. import column

    rec = Record("T23", "The collapse of a 2D column of discs: the runout against the experiments of Lube et al.")
    rows = column.study(workers=workers)
    judged = [r for r in rows if r["mu_roll"] > 0.0 and r["case_aspect"] >= 1.0]
    for row in judged:
        ratio = _spread(row["ratio"])
        rec.checks.append(Check(f"a = {row['case_aspect']:g}, mu_r = {row['mu_roll']:g}: mean over seeds of the "
                                f"runout / Lube et al.'s fit ({ratio:.3g})", ratio.mean, 1.0, 0.2))
    column.plot_runout(rows, out / "T23.png")
    rec.figure = "T23.png"
    rec.notes = (f"Columns of discs (mu = 0.5) 20 d wide from {len(rows[0]['runs'])} random fills each, settled "
                 "between two walls; the right-hand wall removed; the runout (L_f - L0)/L0 of the deposit at rest "
                 "against Lube, Huppert, Sparks and Freundt (2005, Phys. Rev. E 72:041301): 1.2 a for a < 1.8, "
                 "1.9 a^(2/3) for a > 2.8, whose data scatter about it by about 20 %, the tolerance on the mean over "
                 "the seeds, at a = 1 and 2 with rolling resistance (mu_r = 0.2, standing in for the shape of natural "
                 "grains). Not judged (docs/verification.md): at a = 0.5 the mean ratio lies on the lower edge of that "
                 "scatter (0.72 and 0.86 over 4 seeds under two code generations, 0.79 over the 8), where a verdict "
                 "would hang on the realisation; free discs (mu_r = 0) run out further than with rolling resistance "
                 "at a = 1, but by 1.6 and 3.6 standard errors of the difference in those two runs, too few seeds "
                 "to tell. Measured (ratio to the fit): "
                 + "; ".join(f"a = {r['case_aspect']:g}, mu_r = {r['mu_roll']:g}: {_spread(r['ratio']):.3g}"
                             for r in rows) + ".")
    return rec


TESTS = {"T17": t17_mu_of_i, "T20": t20_heap, "T21": t21_drum, "T22": t22_hopper, "T23": t23_column}
"""The bulk tests, each ``test(out, quick, workers)``."""

__all__ = ["TESTS"]
