"""``railnet optimise``: optimisers with the simulator in the loop (storage placement and sizing; timetable)."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated

import typer

from railnet.cliutil import exit_with_problems, writes_output_dir
from railnet.errors import InputError, Problem

app = typer.Typer(help="Optimisers with the simulator in the loop: storage placement and sizing, timetable.",
                  no_args_is_help=True)

DelaysRuns = Annotated[int, typer.Option(
    help="robust: score every candidate on this many seeded runs of the scenario's delay model (its delays: "
         "block, else the delays study's default), the same seeds for every candidate; 0: deterministic only")]
DelaysSeed = Annotated[int, typer.Option(help="seed of the runs with delays (run k: SeedSequence([SEED, k]))")]
DelaysQuantile = Annotated[float | None, typer.Option(
    help="robust objective: this quantile (0-1) of the candidate's per-run values instead of their mean")]


def _robust(runs: int, seed: int, quantile: float | None):
    from railnet.optimise.robust import RobustSpec

    if runs < 0:
        raise InputError(Problem("--delays-runs", "", f"must be >= 0, got {runs}"))
    if runs == 0:
        if quantile is not None:
            raise InputError(Problem("--delays-quantile", "", "needs --delays-runs >= 1"))
        return None
    return RobustSpec(runs, seed, quantile).check()


@app.command("storage")
@writes_output_dir("optimise storage")
def storage(
    scenario: Annotated[Path, typer.Argument(help="scenario file (the traffic the devices serve)")],
    candidates: Annotated[str, typer.Option(
        help="candidate sites, comma list: substation ids (SSE05) or TRACK:KM points (1:62.3)")],
    budget_eur: Annotated[float, typer.Option(help="total investment allowed [EUR]")],
    out: Annotated[Path, typer.Option(help="output directory")],
    kinds: Annotated[str, typer.Option(
        help="device kinds: battery, supercap, reversible")] = "battery,supercap,reversible",
    sizes: Annotated[list[str] | None, typer.Option(
        help="per kind, KIND=SIZE[/MW],... (battery/supercap: usable kWh and converter MW; reversible: MW); "
             "repeat for several kinds. Defaults: battery=392.2/2,784.4/4 supercap=20/3 reversible=2,4")] = None,
    objective: Annotated[str, typer.Option(help="npv (net present value) or energy (lifetime energy saved)")] = "npv",
    method: Annotated[str, typer.Option(help="auto, exhaustive, or milp (MILP + greedy with re-evaluation)")] = "auto",
    max_exhaustive: Annotated[int, typer.Option(help="auto: exhaustive up to this many configurations")] = 64,
    max_devices: Annotated[int | None, typer.Option(help="at most this many devices (default: one per site)")] = None,
    runs_per_day: Annotated[float, typer.Option(help="times a day the simulated traffic happens")] = 1.0,
    days_per_year: Annotated[float, typer.Option(help="operating days a year")] = 365.0,
    energy_price: Annotated[float, typer.Option(help="energy price [EUR/MWh]")] = 100.0,
    horizon_years: Annotated[int, typer.Option(help="evaluation period [years]")] = 15,
    discount_rate: Annotated[float, typer.Option(help="discount rate a year (0.04 = 4 %)")] = 0.0,
    battery_eur_per_kwh: Annotated[float, typer.Option(help="battery price [EUR/kWh] (thesis 4.6)")] = 600.0,
    supercap_eur_per_kwh: Annotated[float, typer.Option(help="supercapacitor price [EUR/kWh usable]")] = 10_000.0,
    supercap_eur_per_kw: Annotated[float, typer.Option(help="supercapacitor converter price [EUR/kW]")] = 100.0,
    inverter_eur_per_kw: Annotated[float, typer.Option(help="reversible substation inverter [EUR/kW]")] = 200.0,
    inverter_efficiency: Annotated[float, typer.Option(help="reversible substation inverter efficiency")] = 0.97,
    keep_storage: Annotated[bool, typer.Option(
        help="keep the scenario's and topology's own devices (default: start from none)")] = False,
    dt: Annotated[float | None, typer.Option("--dt", help="time step [s], overrides the scenario's dt_s")] = None,
    workers: Annotated[int, typer.Option(help="local worker processes")] = 1,
    scheduler: Annotated[str | None, typer.Option(help="Dask scheduler tcp://HOST:PORT to run the cases on")] = None,
    dask_local: Annotated[bool, typer.Option(help="start a Dask LocalCluster of --workers processes")] = False,
    delays_runs: DelaysRuns = 0,
    delays_seed: DelaysSeed = 0,
    delays_quantile: DelaysQuantile = None,
) -> None:
    """Place and size lineside storage (batteries, supercapacitors, reversible substations) at candidate sites
    within a budget, maximising the net present value of the energy saved (net of the change of stored energy).

    Every configuration considered is simulated (cached in OUT/cache: an interrupted run resumes). Writes
    storage_configurations.csv (every simulated configuration), storage_marginal.csv (the value of each added
    device, greedy with re-evaluation), storage.json, storage.png and storage.html.

    Example: railnet optimise storage timetables/thesis/etr1000_oneway_sim1.yaml --candidates SSE04,SSE05,SSE06,SSE07
    --budget-eur 1500000 --kinds battery,reversible --runs-per-day 15 --workers 2 --out out/storage
    """
    import dataclasses
    import math

    from railnet import load_scenario
    from railnet.optimise import storage_model as sm
    from railnet.optimise.storage import PlacementProblem, optimise
    from railnet.optimise.storage_report import findings, write_outputs
    from railnet.optimise.storage_value import DEFAULT_COSTS, Economics, check
    from railnet.sweep import CaseFailed, SweepError

    t0 = time.perf_counter()
    try:
        if out.exists() and not out.is_dir():
            raise InputError(Problem("--out", "", f"must be a directory, {out} is a file"))
        if workers < 1:
            raise InputError(Problem("--workers", "", f"must be at least 1, got {workers}"))
        if objective not in ("npv", "energy"):
            raise InputError(Problem("--objective", "", f"expected npv or energy, got {objective!r}"))
        if dt is not None and not (math.isfinite(dt) and 0 < dt <= 10):
            raise InputError(Problem("--dt", "", f"must be in (0, 10] s, got {dt}"))
        if not (math.isfinite(inverter_efficiency) and 0 < inverter_efficiency <= 1):
            raise InputError(Problem("--inverter-efficiency", "", f"must be within (0, 1], got {inverter_efficiency}"))
        if max_devices is not None and max_devices < 1:
            raise InputError(Problem("--max-devices", "", f"must be at least 1, got {max_devices}"))
        if not (math.isfinite(budget_eur) and budget_eur >= 0):
            raise InputError(Problem("--budget-eur", "", f"must be a finite amount >= 0 EUR, got {budget_eur}"))
        scn = load_scenario(scenario)
        if scn.spec.power.supply != "auto":
            raise InputError(Problem(str(scenario), "power.supply", "storage needs the DC network, not an ideal "
                                                                    "supply"))
        sites = sm.parse_sites(candidates, scn.topology)
        ks = sm.parse_kinds(kinds)
        options = sm.parse_sizes(sizes or [], ks)
        costs = dict(DEFAULT_COSTS)
        costs["battery"] = dataclasses.replace(costs["battery"], eur_per_kwh=battery_eur_per_kwh)
        costs["supercap"] = dataclasses.replace(costs["supercap"], eur_per_kwh=supercap_eur_per_kwh,
                                                eur_per_kw=supercap_eur_per_kw)
        costs["reversible"] = dataclasses.replace(costs["reversible"], eur_per_kw=inverter_eur_per_kw)
        econ = Economics(runs_per_day, days_per_year, energy_price, horizon_years, discount_rate, costs)
        check(econ)
        prob = PlacementProblem(str(scenario), sites, options, budget_eur, econ, objective, keep_storage, dt,
                                inverter_efficiency, robust=_robust(delays_runs, delays_seed, delays_quantile))
        if prob.robust is not None:
            from railnet.studies.delays.draw import sampler

            sampler(scn)  # the delay model checked before any case
        res = optimise(prob, method=method, max_exhaustive=max_exhaustive, max_devices=max_devices,
                       workers=workers, scheduler=scheduler, dask_local=dask_local, cache_dir=out / "cache")
    except InputError as exc:
        exit_with_problems(exc.problems)
    except SweepError as exc:
        exit_with_problems([Problem("--scheduler" if scheduler else "--workers", "", str(exc))])
    except CaseFailed as exc:
        typer.echo(str(exc), err=True)
        raise typer.Exit(1) from None
    inputs = {"candidates": [s.label for s in sites], "options": [o.label for o in options],
              "budget_eur": budget_eur, "objective": objective, "method": method, "keep_storage": keep_storage,
              "dt_s": dt, "inverter_efficiency": inverter_efficiency, "economics": econ.as_dict(),
              "delays_runs": delays_runs, "delays_seed": delays_seed, "delays_quantile": delays_quantile}
    paths = write_outputs(prob, res, out, inputs)
    for line in findings(prob, res):
        typer.echo(line)
    typer.echo(f"{res.simulations} simulations in {time.perf_counter() - t0:.1f} s on {workers} worker(s): "
               + ", ".join(str(p) for p in paths))


@app.command("timetable")
@writes_output_dir("optimise timetable")
def timetable(
    scenario: Annotated[Path, typer.Argument(help="scenario YAML with a timetable (scheduled services)")],
    out: Annotated[Path, typer.Option("--out", help="output directory")],
    vars_: Annotated[str, typer.Option("--vars", help="decision variables: offsets, dwell, coasting, braking, "
                                                      "style (= coasting,braking), comma separated")] = "offsets",
    bounds: Annotated[list[str] | None, typer.Option(
        "--bounds", help="KIND=LO:HI, repeatable or comma separated; defaults offsets=-120:120 [s], dwell=0:60 "
                         "[s], coasting=0:5 [%], braking=0.4:0.9 [m/s2]")] = None,
    per: Annotated[str, typer.Option(help="one set of variables per service, or per pattern leg")] = "service",
    services: Annotated[str, typer.Option(help="only these services or pattern legs (comma separated)")] = "",
    budget_evals: Annotated[int, typer.Option("--budget-evals", help="simulations at most")] = 40,
    seed: Annotated[int, typer.Option(help="random seed (the search is deterministic for a seed)")] = 1,
    method: Annotated[str, typer.Option(help="pattern (batched compass search from the base) or de (differential "
                                             "evolution)")] = "pattern",
    min_headway_s: Annotated[float | None, typer.Option(
        "--min-headway-s", help="minimum headway [s] (default: from the block layout, else 180 s)")] = None,
    max_delay_s: Annotated[float, typer.Option(
        "--max-delay-s", help="reject a timetable in which a train arrives more than this later than its own new "
                              "timetable (beyond the base run's delay there) [s]")] = 60.0,
    punctuality: Annotated[float, typer.Option(
        "--punctuality-kwh-per-min", help="penalty per minute of lateness against the base timetable [kWh/min]")
    ] = 0.0,
    workers: Annotated[int, typer.Option(help="local worker processes")] = 1,
    scheduler: Annotated[str | None, typer.Option(help="Dask scheduler tcp://HOST:PORT")] = None,
    dask_local: Annotated[bool, typer.Option("--dask-local", help="start a Dask LocalCluster")] = False,
    cache: Annotated[Path | None, typer.Option(help="result cache (default OUT/cache): a rerun resumes")] = None,
    delays_runs: DelaysRuns = 0,
    delays_seed: DelaysSeed = 0,
    delays_quantile: DelaysQuantile = None,
) -> None:
    """Departure offsets, dwells and driving style that minimise substation energy net of storage, keeping the
    minimum headways, minimum dwells and the bounds; writes optimised_scenario.yaml (railnet run works on it),
    services.csv, evaluations.csv, pairs_*.csv, report.html with PNGs and summary.json.

    Example: railnet optimise timetable timetables/direttissima_peak.yaml --per pattern --vars offsets,style
    --budget-evals 24 --workers 2 --out out/opt_peak
    """
    import math

    from railnet.optimise.timetable import Settings, optimise_timetable
    from railnet.optimise.timetable_output import write_all
    from railnet.optimise.timetable_search import RunOptions
    from railnet.optimise.timetable_vars import parse_bounds, parse_vars
    from railnet.sweep import SweepError

    try:
        if out.exists() and not out.is_dir():
            raise InputError.single("--out", "", f"must be a directory, {out} is a file")
        if workers < 1:
            raise InputError.single("--workers", "", f"must be at least 1, got {workers}")
        if min_headway_s is not None and not math.isfinite(min_headway_s):
            raise InputError.single("--min-headway-s", "", f"must be finite, got {min_headway_s}")
        st = Settings(kinds=parse_vars(vars_), bounds=parse_bounds(bounds or []), per=per,
                      budget_evals=budget_evals, seed=seed, method=method, weight_kwh_per_min=punctuality,
                      min_headway_s=min_headway_s, max_delay_s=max_delay_s,
                      services=tuple(x.strip() for x in services.split(",") if x.strip()),
                      options=RunOptions(workers=workers, scheduler=scheduler, dask_local=dask_local,
                                         cache_dir=str(cache if cache is not None else out / "cache"),
                                         progress=True),
                      robust=_robust(delays_runs, delays_seed, delays_quantile))
        outcome = optimise_timetable(scenario, st)
        summ = write_all(outcome, out)
    except InputError as exc:
        exit_with_problems(exc.problems)
    except SweepError as exc:
        typer.echo(f"railnet optimise timetable: {exc}", err=True)
        raise typer.Exit(2) from None
    from railnet.io.writers import write_json
    from railnet.optimise.timetable import robust_summary

    rob = robust_summary(outcome)
    if rob is not None:
        write_json(out / "robust.json", rob)
        for name in ("robust", "deterministic"):
            r = rob[name]
            typer.echo(f"{name} answer (evaluation {r['evaluation']}): saving {r['deterministic_saving_kwh']:,.1f} kWh "
                       f"without delays, {r['robust_saving_kwh']:,.1f} kWh with delays ({rob['objective']} of "
                       f"{rob['runs']} runs, seed {rob['seed']})" + (" (the same)" if name == "deterministic"
                                                                     and rob["same"] else ""))
    s, pc, e = summ["saving"], summ["punctuality_cost"], summ["evaluations"]
    typer.echo(f"saving {s['substations_net_kwh']:,.1f} kWh ({s['substations_net_pct'] or 0:.2f} %) of substation "
               f"energy net of storage; punctuality cost {pc['lateness_vs_base_min']:,.1f} min against the base "
               f"timetable; {e['simulated']} simulations in {e['search_wall_s']:,.1f} s; results in {out}")
