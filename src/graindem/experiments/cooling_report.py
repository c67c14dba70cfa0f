"""The cooling benchmark's numbers from its runs (:mod:`graindem.experiments.cooling`): the reference tau and
its scatter, each run's error, the wall time each code needs for a target error, their ratio, the text summary
and the figure; and :func:`benchmark`, the whole of ``graindem bench --case cooling``."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from ..io import save_figure
from .convergence import target_crossing
from .cooling import binary_collisions, generate, run_benchmark, series_label

__all__ = ["benchmark", "format_summary", "plot", "predict", "stem", "summarise", "summary_of", "wall_time_at"]


def wall_time_at(points: list[tuple[float, float]], target: float, floor: float) -> dict:
    """Wall time [s] a code needs for a relative error ``target`` in tau, from its runs ``points`` (wall time
    [s], |error|) in the order of increasing steps per contact, when errors are known to within ``floor`` (the
    statistical scatter: twice the error bar).

    A run misses the target when its error exceeds it by more than the floor, and is consistent with it
    otherwise. The target is reached at the first run from which no finer run misses it: the time lies between
    the wall time of the run before (``lower``) and its own (``upper``), and ``seconds`` interpolates linearly in
    log-log between the two runs' errors, its error taken as at least half the floor (one error bar) and kept
    within the bracket. ``kind``: "value" (interpolated inside the bracket), "at most" (``upper`` is a bound:
    the cheapest run is consistent already, or the run that reaches the target has an error above it),
    "not reached" (the finest run misses it) or "below the scatter" (target < floor)."""
    none = {"seconds": None, "lower": None, "upper": None}
    if target < floor:
        return {**none, "kind": "below the scatter"}
    wall = [w for w, _ in points]
    error = [e for _, e in points]
    misses = [k for k, e in enumerate(error) if e > target + floor]
    k = misses[-1] + 1 if misses else 0
    if k == len(points):
        return {**none, "kind": "not reached"}
    if k == 0:
        return {"seconds": wall[0], "lower": None, "upper": wall[0], "kind": "at most"}
    e0, e1 = math.log(error[k - 1]), math.log(max(error[k], 0.5 * floor))
    x = min(1.0, (math.log(target) - e0) / (e1 - e0)) if e1 < e0 else 1.0
    seconds = math.exp(math.log(wall[k - 1]) + x * (math.log(wall[k]) - math.log(wall[k - 1])))
    return {"seconds": seconds, "lower": wall[k - 1], "upper": wall[k], "kind": "value" if x < 1.0 else "at most"}


def summarise(runs: list[dict], reference_steps: float, targets=(0.01, 0.001)) -> dict:
    """The benchmark's numbers for one restitution from its ``runs`` (records of :func:`run_cooling`; the dt
    series of each code from seed 0, more seeds at ``reference_steps`` steps per contact).

    The reference tau is the mean over graindem's seeds at the reference steps; the scatter s of one run's tau
    is the standard deviation pooled over both codes' seeds there (:class:`graindem.experiments.seeds.Spread`).
    Each run's error is tau / tau_ref - 1 with the error bar ``s sqrt(1 + 1/k)`` (its own scatter and that of
    the mean of k seeds); errors below twice that bar are taken as unresolved (:func:`wall_time_at`).
    """
    from .seeds import Spread

    timed = [r for r in runs if "collisions" not in r]
    at_reference = {}
    for label in ("graindem", "lammps"):
        taus = [r["tau"] for r in timed if series_label(r) == label and r["steps_per_contact"] == reference_steps]
        if len(taus) >= 2:
            at_reference[label] = Spread.of(taus)
    reference = at_reference["graindem"]
    scatter = Spread.pooled_std(list(at_reference.values()))
    bar = scatter / reference.mean * math.sqrt(1.0 + 1.0 / reference.n)
    first = timed[0]
    out = {
        "restitution": first["restitution"], "particles": first["particles"], "phi": first["phi"],
        "mu": first["mu"], "duration_collisions": first["duration_collisions"], "reference_steps": reference_steps,
        "tau_reference": reference.mean, "tau_at_reference": {k: v.as_dict() for k, v in at_reference.items()},
        "scatter_relative": scatter / reference.mean, "error_bar": bar, "floor": 2.0 * bar,
        "tau_kinetic_theory": first["tau_kinetic_theory"],
        "tau_soft_sphere_estimate": first["tau_soft_sphere_estimate"],
        "reference_over_kinetic_theory": reference.mean / first["tau_kinetic_theory"] - 1.0,
        "reference_over_soft_sphere_estimate": reference.mean / first["tau_soft_sphere_estimate"] - 1.0,
        "series": {}, "collisions": {},
    }
    if "lammps" in at_reference:
        lammps = at_reference["lammps"]
        out["lammps_minus_graindem_at_reference"] = {"relative": lammps.mean / reference.mean - 1.0,
                                                     "sem": reference.sem_of_difference(lammps) / reference.mean}
    for label in ("graindem", "graindem-first-order", "lammps"):
        rows = sorted((r for r in timed if series_label(r) == label and r["seed"] == 0),
                      key=lambda r: r["steps_per_contact"])
        if not rows:
            continue
        points = [{"steps_per_contact": r["steps_per_contact"], "wall_seconds": r["loop_seconds"],
                   "tau": r["tau"], "error": r["tau"] / reference.mean - 1.0,
                   "particle_steps_per_s": r["particle_steps_per_s"]} for r in rows]
        pairs = [(p["wall_seconds"], abs(p["error"])) for p in points]
        out["series"][label] = {"points": points,
                                "wall_time_at": {f"{t:g}": wall_time_at(pairs, t, 2.0 * bar) for t in targets}}
    ours, theirs = out["series"].get("graindem"), out["series"].get("lammps")
    if ours and theirs:
        out["wall_time_ratio_lammps_over_graindem"] = {
            key: _ratio(theirs["wall_time_at"][key], ours["wall_time_at"][key]) for key in ours["wall_time_at"]}
    for r in runs:
        if "collisions" in r:
            out["collisions"].setdefault(series_label(r), []).append(
                {k: r[k] for k in ("steps_per_contact", "steps", "collisions", "acting_at_end", "energy_dissipated",
                                   "elastic_at_end", "energy_per_collision",
                                   "energy_per_collision_over_kinetic_theory", "duration_collisions")})
    return out


def _ratio(theirs: dict, ours: dict) -> dict:
    """LAMMPS's wall time over graindem's for one target: the ratio of the estimates (``seconds``) and the range
    that the brackets allow (``lower``, ``upper``; None where a bracket is open)."""
    kind = f"LAMMPS {theirs['kind']}, graindem {ours['kind']}"
    if theirs["seconds"] is None or ours["seconds"] is None:
        return {"ratio": None, "lower": None, "upper": None, "kind": kind}
    lower = theirs["lower"] / ours["upper"] if theirs["lower"] is not None else None
    upper = theirs["upper"] / ours["lower"] if ours["lower"] is not None else None
    return {"ratio": theirs["seconds"] / ours["seconds"], "lower": lower, "upper": upper, "kind": kind}


def format_summary(s: dict) -> str:
    """A summary of :func:`summarise` as text."""
    lines = [f"e = {s['restitution']:g}, N = {s['particles']}, phi = {s['phi']:g}, run of "
             f"{s['duration_collisions']:.3g} free times; reference (graindem, {s['reference_steps']:g} steps per "
             f"contact, {s['tau_at_reference']['graindem']['n']} seeds): tau = {s['tau_reference']:.6e} s",
             f"  scatter of one run {100 * s['scatter_relative']:.2f} %, error bar {100 * s['error_bar']:.2f} %, "
             f"floor {100 * s['floor']:.2f} %",
             f"  kinetic theory (hard spheres) {s['tau_kinetic_theory']:.6e} s: reference "
             f"{100 * s['reference_over_kinetic_theory']:+.2f} %; soft-sphere estimate "
             f"{s['tau_soft_sphere_estimate']:.6e} s: {100 * s['reference_over_soft_sphere_estimate']:+.2f} %"]
    if "lammps_minus_graindem_at_reference" in s:
        d = s["lammps_minus_graindem_at_reference"]
        lines.append(f"  LAMMPS - graindem at the reference: {100 * d['relative']:+.2f} % +- {100 * d['sem']:.2f} %")
    for label, series in s["series"].items():
        points = ", ".join(f"{p['steps_per_contact']:g}: {100 * p['error']:+.2f} % ({p['wall_seconds']:.1f} s)"
                           for p in series["points"])
        lines.append(f"  {label}: {points}")
        for target, at in series["wall_time_at"].items():
            value = "" if at["seconds"] is None else f" {at['seconds']:.3g} s (between {_g(at['lower'])} and " \
                f"{_g(at['upper'])} s)"
            lines.append(f"    {100 * float(target):g} % error: {at['kind']}{value}")
    for target, r in s.get("wall_time_ratio_lammps_over_graindem", {}).items():
        value = "" if r["ratio"] is None else f": {r['ratio']:.3g} (between {_g(r['lower'])} and {_g(r['upper'])})"
        lines.append(f"  wall time LAMMPS / graindem at {100 * float(target):g} % ({r['kind']}){value}")
    model = s.get("binary_collisions")
    if model:
        for scheme in ("graindem", "first_order"):
            points = ", ".join(f"{r['steps_per_contact']:g}: {100 * r['tau_error']:+.3f} %" for r in model[scheme])
            lines.append(f"  predicted from binary collisions, {scheme}: {points}")
        for target, row in s["predicted"].items():
            cells = "; ".join(f"{code} N = {_g(v['steps_per_contact'])}, {_g(v['wall_seconds'])} s"
                              for code, v in row.items() if code != "lammps_over_graindem")
            lines.append(f"  predicted for {100 * float(target):g} % error in tau: {cells}; LAMMPS / graindem = "
                         f"{_g(row['lammps_over_graindem'])}")
    for label, rows in s["collisions"].items():
        for c in rows:
            lines.append(f"  {label} N = {c['steps_per_contact']:g}: {c['collisions']} collisions in "
                         f"{c['duration_collisions']:g} free times ({c['acting_at_end']} acting at the end), "
                         f"{c['energy_per_collision']:.5e} J each = {c['energy_per_collision_over_kinetic_theory']:.4f}"
                         " (1 - e^2) <T>")
    return "\n".join(lines)


def _g(value: float | None) -> str:
    return "-" if value is None or not math.isfinite(value) else f"{value:.3g}"


STYLES = {"graindem": ("o-", "C0", "graindem (second-order contact timing)"),
          "graindem-first-order": ("^:", "C2", "graindem, the peer's first-order scheme"),
          "lammps": ("s--", "C3", "LAMMPS gran/hooke/history")}


def plot(summaries: list[dict], path: Path) -> None:
    """|error in tau| against the wall time of the step loop, one panel per restitution, every run labelled
    with its steps per contact (filled markers: tau above the reference, open: below); the band is the
    statistical floor (twice the error bar), below which an error cannot be told from zero."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    fig, axes = plt.subplots(1, len(summaries), figsize=(6 * len(summaries), 4.6), constrained_layout=True,
                             squeeze=False)
    for ax, s in zip(axes[0], summaries, strict=True):
        for label, series in s["series"].items():
            style, colour, name = STYLES[label]
            wall = [p["wall_seconds"] for p in series["points"]]
            error = [max(abs(p["error"]), 1e-5) for p in series["points"]]
            ax.errorbar(wall, error, yerr=s["error_bar"], fmt=style, color=colour, mfc="none", capsize=2,
                        label=name)
            above = [k for k, p in enumerate(series["points"]) if p["error"] > 0.0]
            ax.plot([wall[k] for k in above], [error[k] for k in above], style[0], color=colour)
            for w, e, p in zip(wall, error, series["points"], strict=True):
                ax.annotate(f"{p['steps_per_contact']:g}", (w, e), textcoords="offset points", xytext=(4, 3),
                            fontsize=7, color=colour)
        model = s.get("binary_collisions")
        for code, scheme in (("graindem", "graindem"), ("lammps", "first_order")):
            if model and code in s["series"]:
                points = s["series"][code]["points"]
                pairs = [(_wall_at(points, r["steps_per_contact"]), max(abs(r["tau_error"]), 1e-5))
                         for r in model[scheme]]
                ax.plot(*zip(*[p for p in pairs if math.isfinite(p[0])], strict=True), "-", lw=2.5, alpha=0.35,
                        color=STYLES[code][1], label=f"{code}: predicted from its binary collisions")
        ax.axhspan(1e-5, s["floor"], color="0.85", label="statistical floor (2 error bars)")
        for target in (0.01, 0.001):
            ax.axhline(target, color="0.4", lw=0.8, ls=":")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylim(1e-4, None)
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set(xlabel="wall time of the step loop, one core [s]", ylabel="|tau / tau_ref - 1|",
               title=f"Haff cooling, e = {s['restitution']:g}, mu = {s['mu']:g}, N = {s['particles']}, "
                     f"phi = {s['phi']:g}\nlabels: t_c / dt; filled: tau too long, open: too short")
        ax.legend(fontsize=7)
    save_figure(fig, path)
    plt.close(fig)


def _steps_for(rows: list[dict], target: float) -> float:
    """The fewest steps per contact from which the predicted |error of tau| stays at most ``target``; NaN when
    the finest misses it (:func:`graindem.experiments.convergence.target_crossing`)."""
    rows = sorted(rows, key=lambda r: r["steps_per_contact"])
    return target_crossing([r["steps_per_contact"] for r in rows], [r["tau_error"] for r in rows], target)


def _wall_at(points: list[dict], steps: float) -> float:
    """A code's wall time [s] at ``steps`` per contact, log-log between its runs (NaN outside them)."""
    n = [p["steps_per_contact"] for p in points]
    if not (math.isfinite(steps) and min(n) <= steps <= max(n)):
        return math.nan
    return math.exp(float(np.interp(math.log(steps), np.log(n), np.log([p["wall_seconds"] for p in points]))))


def predict(summary: dict, model: dict, targets=(0.01, 0.001)) -> None:
    """Add to ``summary`` the binary-collision ``model`` (:func:`graindem.experiments.cooling.binary_collisions`)
    and, per target error of tau, the steps per contact each code needs by it (LAMMPS's from the first-order
    scheme, which is its own to round-off) and the wall time its measured runs take there, with the ratio
    LAMMPS / graindem. The model is checked against the measured errors where they exceed the statistical
    floor; below it, it is the only measure there is."""
    summary["binary_collisions"] = model
    summary["predicted"] = {}
    for target in targets:
        row: dict = {}
        for code, scheme in (("graindem", "graindem"), ("lammps", "first_order")):
            steps = _steps_for(model[scheme], target)
            row[code] = {"steps_per_contact": steps,
                         "wall_seconds": _wall_at(summary["series"][code]["points"], steps)}
        row["lammps_over_graindem"] = row["lammps"]["wall_seconds"] / row["graindem"]["wall_seconds"]
        summary["predicted"][f"{target:g}"] = row


def stem(particles: int, mu: float) -> str:
    """The start of the benchmark's file names: ``cooling-N<particles>``, with ``-mu<mu>`` for frictional spheres."""
    return f"cooling-N{particles}" + (f"-mu{mu:g}" if mu > 0.0 else "")


def summary_of(runs: list[dict], steps_per_contact) -> dict:
    """:func:`summarise` of one restitution's ``runs`` (the reference at the finest of ``steps_per_contact``) with
    the prediction of its binary collisions at each of them (:func:`predict`) for smooth spheres: that of a
    rough gas would need the spins its collisions give the spheres, which the model does not follow."""
    first = runs[0]
    summary = summarise(runs, max(steps_per_contact))
    if first["mu"] == 0.0:  # a rough gas's tau depends also on how its collisions spin the spheres up
        case = generate(first["particles"], first["phi"], first["restitution"], first["mu"])
        predict(summary, binary_collisions(case, sorted(steps_per_contact)))
    return summary


def benchmark(restitutions=(0.9, 0.7), particles: int = 8000, phi: float = 0.1, mu: float = 0.0,
              steps_per_contact=(5, 10, 20, 40, 80, 160, 400), first_order=(5, 10, 20, 40, 80, 160), seeds: int = 3,
              haff_times: float = 1.0, count_duration: float = 3.0, lmp: str | None = None,
              out: Path | None = None, report=print) -> list[dict]:
    """The whole cooling benchmark: for each restitution, :func:`graindem.experiments.cooling.run_benchmark`
    (``lmp`` the LAMMPS executable), :func:`summarise`, and the noise-free error of tau that the gas's binary
    collisions predict at each dt in both schemes (:func:`graindem.experiments.cooling.binary_collisions`,
    :func:`predict`). With ``out`` (a directory), every run is saved as it ends to
    ``cooling-N<particles>[-mu<mu>]-e<e>.json`` (with the summary at the end) and the figure to
    ``cooling-N<particles>[-mu<mu>].png`` (:func:`stem`). ``report`` gets a line per run and the summaries.
    Returns the summaries.

    Its length, at the defaults on one core of this project's machines: about 20 minutes."""
    from ..io import atomic_write_json

    summaries = []
    for e in restitutions:
        path = None if out is None else Path(out) / f"{stem(particles, mu)}-e{e:g}.json"
        runs: list[dict] = []

        def save(record: dict, runs=runs, path=path) -> None:
            record["load_average"] = os.getloadavg()[0]  # the machine's load when the run ended: it shares cores
            runs.append(record)
            if path is not None:
                atomic_write_json(path, {"runs": runs})
            counted = f", {record['collisions']} collisions" if "collisions" in record else ""
            label = series_label(record) + (" (counting)" if counted else "")
            report(f"  e = {record['restitution']:g} {label:<30} N = {record['steps_per_contact']:>5g} "
                   f"seed {record['seed']}: tau = {record['tau']:.6e} s, loop {record['loop_seconds']:7.2f} s "
                   f"({record['particle_steps_per_s']:.3g} particle-steps/s){counted}")

        run_benchmark(e, particles, phi, mu, steps_per_contact, first_order, seeds, haff_times, count_duration,
                      lmp=lmp, on_run=save)
        summary = summary_of(runs, steps_per_contact)
        if path is not None:
            atomic_write_json(path, {"runs": runs, "summary": summary})
        summaries.append(summary)
        report(format_summary(summary))
    if out is not None:
        plot(summaries, Path(out) / f"{stem(particles, mu)}.png")
    return summaries
