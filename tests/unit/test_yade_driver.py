"""The YADE side of the triaxial comparison (graindem.experiments.yade_triaxial) without YADE: its rows are read
the way graindem's are, and a missing YADE is named with its fix. (The comparison itself needs Debian's yade,
which CI does not install: `python -m graindem.experiments.yade_triaxial DIR`.)"""

import numpy as np
import pytest

from graindem.experiments import yade_triaxial
from graindem.experiments.triaxial import angles


def test_yade_rows_take_the_reading_of_graindems_and_give_the_angles(tmp_path):
    ea = np.linspace(0.0, 0.2, 41)
    s3 = np.full_like(ea, 1e5)
    s1 = s3 * (1.0 + 1.5 * np.minimum(ea / 0.02, 1.0))  # sigma1 / sigma3 = 2.5 from 2 % strain on
    header = "step,time,axial_strain,volumetric_strain,strain_x,strain_y,sigma_x,sigma_y,sigma_z,q_over_p,porosity"
    table = np.column_stack([np.arange(41) * 500, ea, ea, -0.1 * ea, -ea, -ea, s3, s3, s1, 0.0 * ea, 0.4 + 0 * ea])
    np.savetxt(tmp_path / "yade.csv", table, delimiter=",", header=header, comments="")
    rows = yade_triaxial.yade_rows(tmp_path / "yade.csv")
    assert rows[10]["sigma_axial"] == pytest.approx(2.5e5) and rows[10]["sigma_lateral"] == pytest.approx(1e5)
    read = angles(rows)
    assert read["phi_peak"] == pytest.approx(np.degrees(np.arcsin(1.5 / 3.5)))
    assert read["phi_critical"] == pytest.approx(read["phi_peak"])
    assert read["psi_peak"] > 0.0  # it dilates


def test_a_missing_yade_is_named_with_its_fix(tmp_path, monkeypatch):
    monkeypatch.setattr(yade_triaxial, "find_yade", lambda: None)
    with pytest.raises(RuntimeError, match="apt-get install -y yade"):
        yade_triaxial.run_yade(tmp_path, tmp_path / "sample.npz")
