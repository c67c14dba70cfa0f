"""T25: regular packings under servo-controlled walls and in a servo-controlled periodic cell against their closed
forms (:mod:`graindem.experiments.lattices`): the stress control, the boundary and Love-Weber stresses, and the
statics of contact networks with and without friction."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .checks import Check, Record
from .plots import _finish_figure, _label_panel, plt


def t25_lattices(out: Path, quick: bool) -> Record:
    from .. import lattices

    rec = Record("T25", "Packings under servo control: a Hertz simple-cubic packing under isotropic pressure "
                        "between walls, and FCC arrays in a periodic cell compressed along a cube axis to failure")
    cubic = lattices.hertz_cubic()
    fcc = [lattices.fcc_failure(mu, layers=4) for mu in (0.0, 0.25, 0.5)]
    rec.checks += [
        Check("Hertz simple cubic, 5^3 spheres at 1 MPa: mean contact force [N] against p (L/n)^2",
              cubic["force"], cubic["exact"]["force"], 0.01),
        Check("Hertz simple cubic: volumetric strain against the Hertz overlaps of the spheres and the walls",
              cubic["volumetric_strain"], cubic["exact"]["volumetric_strain"], 0.01),
        Check("Hertz simple cubic: Love-Weber mean stress [Pa] against the walls' boundary stress",
              cubic["love_weber"], cubic["boundary"], 0.02),
        *(Check(f"FCC cell, 32 spheres, mu = {f['mu']:g}: largest sigma_1 / sigma_3 against Thornton's "
                "2 (1 + mu) / (1 - mu)", f["ratio"], f["thornton"], 0.02) for f in fcc),
    ]
    fig, (ax_fcc, ax_sc) = plt.subplots(1, 2, figsize=(9.6, 4.0), constrained_layout=True)
    for f in fcc:
        strain, ratio = np.array(f["series"]).T
        line, = ax_fcc.plot(strain * 1e3, ratio, "-", label=f"graindem, mu = {f['mu']:g}")
        ax_fcc.axhline(f["thornton"], color=line.get_color(), ls="--", lw=1)
    ax_fcc.plot([], [], "k--", lw=1, label="Thornton 1979: 2 (1 + mu) / (1 - mu)")
    forces = np.array(cubic["contact_forces"])
    pairs = np.array(cubic["pairs"])
    ax_sc.plot(np.flatnonzero(pairs), forces[pairs], ".", ms=3, label="sphere-sphere contacts")
    ax_sc.plot(np.flatnonzero(~pairs), forces[~pairs], ".", ms=3, label="sphere-wall contacts")
    ax_sc.axhline(cubic["exact"]["force"], color="k", ls="--", lw=1, label="p (L/n)^2, L from the Hertz overlaps")
    ax_sc.set_ylim(0.99 * cubic["exact"]["force"], 1.01 * cubic["exact"]["force"])  # the check's tolerance
    ax_sc.ticklabel_format(axis="y", useOffset=False)
    _label_panel(ax_sc, "contact", "normal force [N]")
    _finish_figure(fig, ax_fcc, out, rec, "axial strain [1e-3]", "sigma_z / sigma_3",
                   "T25: FCC cells to failure; Hertz simple cubic at 1 MPa")
    rec.notes = ("The simple cubic packing is compressed by frictionless walls, the FCC arrays in a periodic cell, "
                 "both driven by graindem.servo to the target stresses; the closed forms are in "
                 "graindem.experiments.lattices. Thornton (1979, Geotechnique 29:441) gives the failure of an FCC "
                 "array of rigid spheres; the cell has every sphere alike, so the ratio holds to first order in "
                 "overlap over diameter. Between walls the frictional arrays fail early (2.94 for mu = 0.25, 4.28 "
                 "for mu = 0.5): a sphere on a wall misses the shear its mirror image would carry.")
    return rec
