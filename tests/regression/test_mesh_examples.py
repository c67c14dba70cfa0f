"""The mesh experiments' quick versions: a silo whose floor and wall friction carry the bed's weight, and a
mixer whose paddle's torque and the energy ledger agree on the power drawn (graindem.experiments.silo,
graindem.experiments.mixer; the full runs are in docs/meshes.md)."""

import numpy as np

from graindem.experiments import mixer, silo


def test_a_settled_silo_bed_is_carried_by_its_floor_and_wall_friction():
    """At rest the floor's force plus the wall's friction equals the weight; what is left over is the change of
    the bed's momentum over the window of the average, which a settled bed (kinetic energy below 1e-6 M g d
    here) keeps below 1e-3 of its weight. The wall's mobilised friction cannot exceed its Coulomb limit, contact
    by contact, so neither can their sum: |sum tau| / sum sigma <= mu_w."""
    result = silo.run(height=0.045, threads=1, settled=1e-6)
    assert result.particles > 800
    assert abs(result.balance) < 1e-3
    assert 0.0 < result.wall_force < 0.5 * result.weight
    assert 0.0 < result.mu_mobilised <= silo.MU_WALL
    assert 1100.0 < result.bulk_density < 1600.0  # solid fraction 0.44 to 0.64: a random packing of spheres


def test_the_paddle_torque_and_the_ledger_agree_on_the_power():
    """The motor's work, the integral of -T . omega over every step, and the ledger's wall work, booked contact
    by contact from the same forces at the same contact points, are the same sum in another order: they agree
    to rounding. The ledger closes over the paddle's work to its second-order accuracy."""
    result = mixer.run(turn=0.05, threads=1, settle=0.1, height=0.02)
    assert result.ledger_wall_work > 0.0  # the paddle pushes the grains
    assert abs(result.balance) < 1e-9
    assert abs(result.ledger_drift) < 0.05
    assert np.isfinite(result.mean_torque) and result.mean_torque < 0.0  # the grains hold the paddle back
