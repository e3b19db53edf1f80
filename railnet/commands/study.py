"""``railnet study``: the studies of thesis chapter 4 (feasibility 4.3, traffic 4.4, signalling 4.5)."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Annotated

import typer

from railnet.cliutil import exit_with_problems, writes_output_dir
from railnet.errors import InputError, Problem
from railnet.studies.common import Runner

app = typer.Typer(help="Studies of thesis chapter 4: feasibility (4.3), traffic (4.4), signalling (4.5).",
                  no_args_is_help=True)


def _fail(exc: InputError) -> None:
    exit_with_problems(exc.problems)


def _out_dir(out: Path) -> None:
    if out.exists() and not out.is_dir():
        _fail(InputError(Problem("--out", "", f"must be a directory, {out} is a file")))


Workers = Annotated[int, typer.Option(help="local worker processes (with --dask-local: LocalCluster workers)")]
Scheduler = Annotated[str | None, typer.Option(
    help="run the cases on the Dask cluster at this scheduler, tcp://HOST:PORT (needs railnet[cluster])")]
DaskLocal = Annotated[bool, typer.Option(help="run the cases on a Dask LocalCluster started for this study")]
Cache = Annotated[bool, typer.Option(
    help="keep each finished case in OUT/cache and reuse it: a rerun (after an interruption, or with more cases) "
         "computes only the cases not yet there")]


def _runner(out: Path, workers: int, scheduler: str | None, dask_local: bool, cache: bool) -> Runner:
    if scheduler is not None and dask_local:
        raise InputError(Problem("--scheduler", "", "give either --scheduler or --dask-local, not both"))
    if workers < 1:
        raise InputError(Problem("--workers", "", f"must be >= 1, got {workers}"))
    return Runner(workers=workers, scheduler=scheduler, dask_local=dask_local,
                  cache_dir=out / "cache" if cache else None)


def _span(text: str) -> tuple[float, float]:
    try:
        a, b = (float(x) for x in text.split(":"))
    except ValueError:
        raise InputError(Problem("--span", "", f"expected FROM_KM:TO_KM, got {text!r}")) from None
    return a, b


@app.command("feasibility")
@writes_output_dir("study feasibility")
def feasibility(
    scenario: Annotated[Path | None, typer.Argument(
        help="scenario with one mission run (kind: mission); or give --vehicle and --topology", show_default=False)
    ] = None,
    span: Annotated[str, typer.Option(help="span between two substations, FROM:TO [km]")] = "",
    out: Annotated[Path, typer.Option(help="output directory")] = Path("out/feasibility"),
    vehicle: Annotated[str | None, typer.Option(help="bundled vehicle name or file (without SCENARIO)")] = None,
    topology: Annotated[str | None, typer.Option(help="bundled topology name or file (without SCENARIO)")] = None,
    target_kmh: Annotated[float | None, typer.Option(
        help="cruising speed [km/h] (without SCENARIO; default: vehicle top speed capped by the line)")] = None,
    blending: Annotated[str | None, typer.Option(
        help="override the vehicle's blending (without SCENARIO): electric_first, proportional, pneumatic_only, "
             "electric_request (the thesis's E464 braking, docs/studies.md)")] = None,
    requests: Annotated[str, typer.Option(
        help="braking requests of Eq 4.1 [-], FROM:TO:STEP (TO included) or a comma list")] = "0.1:1.0:0.1",
    positions: Annotated[str, typer.Option(
        help="braking positions x/l of Eq 4.2 [-], FROM:TO:STEP or a comma list")] = "0:1:0.1",
    without_storage: Annotated[bool, typer.Option(
        help="also run every case without the batteries at the span's substations")] = True,
    charge_offset_v: Annotated[float, typer.Option(
        help="the batteries' charge threshold above the substation no-load voltage [V]; 0: the thesis's "
             "reversible system, 100: the storage converter default of the traffic scenarios")] = 0.0,
    workers: Workers = 1,
    scheduler: Scheduler = None,
    dask_local: DaskLocal = False,
    cache: Cache = True,
) -> None:
    """Thesis 4.3 feasibility analysis: a train brakes in a span at every braking request x braking position, with
    batteries in parallel with the span's two substations (the thesis's reversible system) and without.

    Writes feasibility.csv (one row per case: braking distance/time, voltage peak, braking-phase energies, a
    warning where braking starts below the target speed), feasibility_maps.png (Figs 4.13/4.18) and
    feasibility_lines.png (Figs 4.11-4.12, 4.14-4.15).

    Example: railnet study feasibility --vehicle etr1000 --topology direttissima --span 29.0:44.2 --workers 2
    (the level span, where the thesis's two 4.3 claims show together; docs/validation.md)
    """
    from railnet.commands.grid import parse_grid
    from railnet.io.writers import atomic_write, write_table
    from railnet.studies import feasibility as fz
    from railnet.studies.figures import feasibility_heatmaps_png, feasibility_lines_png

    t0 = time.perf_counter()
    try:
        _out_dir(out)
        if not span:
            raise InputError(Problem("--span", "", "required: the span FROM_KM:TO_KM between two substations"))
        sp = _span(span)
        req = parse_grid(requests, "--requests", 0.0, 1.0)
        if min(req) <= 0:
            raise InputError(Problem("--requests", "", "braking requests must be > 0 (a fraction of the effort)"))
        pos = parse_grid(positions, "--positions", 0.0, 1.0)
        if not 0.0 <= charge_offset_v <= 1000.0:
            raise InputError(Problem("--charge-offset-v", "", f"must be within 0..1000 V, got {charge_offset_v:g}"))
        runner = _runner(out, workers, scheduler, dask_local, cache)
        with tempfile.TemporaryDirectory(prefix="railnet-feasibility-") as tmp:
            generated = None
            if scenario is None:
                if vehicle is None or topology is None:
                    raise InputError(Problem("SCENARIO", "", "give a scenario file, or --vehicle and --topology"))
                if blending not in (None, "electric_first", "proportional", "pneumatic_only", "electric_request"):
                    raise InputError(Problem("--blending", "", "expected electric_first, proportional, "
                                                               f"pneumatic_only or electric_request, got {blending!r}"))
                generated = fz.mission_scenario(vehicle, topology, sp, Path(tmp) / "feasibility_scenario.yaml",
                                                target_kmh, blending=blending)
            if generated is not None:  # in OUT (once valid), so that cached cases keep naming the same file
                fz.feasibility_cases(generated, req[:1], pos[:1], sp)
                text = generated.read_text()
                generated = out / "feasibility_scenario.yaml"
                if not generated.is_file() or generated.read_text() != text:
                    atomic_write(generated, lambda p: p.write_text(text))
            df = fz.feasibility_sweep(scenario or generated, req, pos, sp, without_storage, runner, charge_offset_v)
    except InputError as exc:
        _fail(exc)
    write_table(out / "feasibility", df, "csv")
    figs = [feasibility_heatmaps_png(df, out / "feasibility_maps.png"),
            feasibility_lines_png(df, out / "feasibility_lines.png")]
    for line in fz.summary_lines(df):
        typer.echo(line)
    typer.echo(f"{len(df)} cases in {time.perf_counter() - t0:.1f} s on {runner.describe()}: "
               f"{out / 'feasibility.csv'}, " + ", ".join(str(f) for f in figs))


@app.command("traffic")
@writes_output_dir("study traffic")
def traffic(
    scenarios: Annotated[list[Path] | None, typer.Argument(
        help="traffic scenario files (default: the ten bundled timetables/thesis/*.yaml)", show_default=False)] = None,
    out: Annotated[Path, typer.Option(help="output directory")] = Path("out/traffic"),
    workers: Workers = 1,
    scheduler: Scheduler = None,
    dask_local: DaskLocal = False,
    cache: Cache = True,
) -> None:
    """Thesis 4.4 traffic scenarios as one study: energy fluxes of the braking window and the state of charge of
    every battery, per scenario.

    Writes traffic.csv (one row per scenario, with what the thesis reports), traffic_batteries.csv (one row per
    battery: SOC start/max/end and gain in %), traffic_energy.png, and soc_<scenario>.png per scenario.

    Example: railnet study traffic --out out/traffic --workers 2
    """
    import pandas as pd

    from railnet.io.writers import write_table
    from railnet.studies.figures import bars_png, soc_png
    from railnet.studies.traffic import THESIS_SOC_TEXT, traffic_study

    t0 = time.perf_counter()
    try:
        _out_dir(out)
        runner = _runner(out, workers, scheduler, dask_local, cache)
        results = traffic_study(scenarios, runner)
    except InputError as exc:
        _fail(exc)
    table = pd.DataFrame([r.row for r in results])
    table["thesis_reports"] = table["scenario"].map(THESIS_SOC_TEXT).fillna("")
    bats = pd.DataFrame([b for r in results for b in r.batteries])
    write_table(out / "traffic", table, "csv")
    write_table(out / "traffic_batteries", bats, "csv")
    figs = [bars_png(table.set_index("scenario"), [
        ("recovered_kwh", "recovered (to the line)"), ("storage_charge_kwh", "into the batteries"),
        ("line_losses_in_window_kwh", "line losses"), ("rheostat_kwh", "rheostat"),
        ("pneumatic_brake_kwh", "pneumatic brake")], out / "traffic_energy.png",
        "energy in the braking window [kWh]", "thesis 4.4 traffic scenarios: energy fluxes while braking")]
    for r in results:
        if len(r.soc):
            figs.append(soc_png(r.soc, out / f"soc_{r.row['scenario']}.png", f"{r.row['scenario']}: batteries"))
    for _, row in table.iterrows():
        b = bats[bats["scenario"] == row["scenario"]]
        gains = ", ".join(f"{x.battery} {x.soc_gain_pct:+.1f} ({x.soc_range_pct:.1f})" for x in b.itertuples())
        typer.echo(f"{row['scenario']}: recovered {row['recovered_kwh']:.0f} kWh, into batteries "
                   f"{row['storage_charge_kwh']:.0f} kWh, rheostat {row['rheostat_kwh']:.0f} kWh; "
                   f"SOC rise while braking % (range over the run) {gains}")
    files = [out / "traffic.csv", out / "traffic_batteries.csv", *figs]
    typer.echo(f"{len(table)} scenarios in {time.perf_counter() - t0:.1f} s on {runner.describe()}: "
               + ", ".join(str(f) for f in files))


@app.command("signalling")
@writes_output_dir("study signalling")
def signalling(
    out: Annotated[Path, typer.Option(help="output directory")] = Path("out/signalling"),
    vehicles: Annotated[str, typer.Option(help="comma list of thesis vehicles: e464, etr1000")] = "e464,etr1000",
    parts: Annotated[str, typer.Option(
        help="comma list of parts: batteries (Figs 4.42-4.43), emergency (4.47-4.48), slowdown (4.44-4.46)")
    ] = "batteries,emergency,slowdown",
    routes: Annotated[str, typer.Option(
        help="routes of the emergency part: short, medium, long")] = "short,medium,long",
    interventions: Annotated[str, typer.Option(help="numbers of emergency interventions, comma list")] = "0,1,2,3",
    batteries: Annotated[str, typer.Option(help="numbers of batteries of the batteries part, comma list")] = "0,1,2,3",
    workers: Workers = 1,
    scheduler: Scheduler = None,
    dask_local: DaskLocal = False,
    cache: Cache = True,
) -> None:
    """Thesis 4.5 signalling impact: recovered energy with and without signalling for 0-3 batteries; energy saved
    against the number of ETCS emergency interventions on short, medium and long routes; a sudden slowdown handled
    by the driver, a service or an emergency intervention.

    Writes signalling_batteries.csv, signalling_emergency.csv, signalling_slowdown.csv and a PNG per part and
    vehicle. Saved energy = energy regenerated to the line minus the extra traction energy the interventions cost
    (against the same route without them).

    Example: railnet study signalling --vehicles e464 --parts emergency --routes short --workers 2
    """
    import pandas as pd

    from railnet.io.writers import write_table
    from railnet.studies import signalling as sg
    from railnet.studies.common import run_study_cases
    from railnet.studies.figures import bars_png, lines_png

    t0 = time.perf_counter()
    try:
        _out_dir(out)
        vs = [v.strip() for v in vehicles.split(",") if v.strip()]
        ps = [p.strip() for p in parts.split(",") if p.strip()]
        for p in ps:
            if p not in ("batteries", "emergency", "slowdown"):
                raise InputError(Problem("--parts", "", f"unknown part {p!r}, expected batteries, emergency, slowdown"))
        if not vs or not ps:
            raise InputError(Problem("--vehicles" if not vs else "--parts", "", "empty list"))
        for v in vs:
            sg.thesis_vehicle(v)
        rs = [r.strip() for r in routes.split(",") if r.strip()]
        for r in rs:
            if r not in ("short", "medium", "long"):
                raise InputError(Problem("--routes", "", f"unknown route {r!r}, expected short, medium, long"))
        ns = sorted({0, *_ints(interventions, "--interventions", 0, 5)})  # 0: the reference of the saving
        bs = _ints(batteries, "--batteries", 0, 4)
        runner = _runner(out, workers, scheduler, dask_local, cache)
        with tempfile.TemporaryDirectory(prefix="railnet-signalling-") as tmp:
            work = Path(tmp)
            cases: list[tuple[str, dict, str]] = []
            for v in vs:
                if "batteries" in ps:
                    cases += [("batteries", lab, f) for lab, f in sg.batteries_cases(v, work, bs)]
                if "emergency" in ps:
                    cases += [("emergency", lab, f) for lab, f in sg.emergency_cases(v, work, rs, ns)]
                if "slowdown" in ps:
                    cases += [("slowdown", lab, f) for lab, f in sg.slowdown_cases(v, work)]
            results = run_study_cases(sg.signalling_case,
                                      [sg.file_case(f, lab.get("planned_train")) for _, lab, f in cases], runner,
                                      "signalling runs")
    except InputError as exc:
        _fail(exc)
    figs = []
    for part in ("batteries", "emergency", "slowdown"):
        rows = [{**lab, **res} for (p, lab, _), res in zip(cases, results, strict=True) if p == part]
        if not rows:
            continue
        df = pd.DataFrame(rows)
        if part == "emergency":
            base = df[df["interventions"] == 0].set_index(["vehicle", "route"])["traction_kwh"]
            keys = list(zip(df["vehicle"], df["route"], strict=True))
            extra = df["traction_kwh"].to_numpy() - base.loc[keys].to_numpy()
            df["extra_traction_kwh"] = extra
            df["saved_kwh"] = df["regen_to_line_kwh"] - extra
        write_table(out / f"signalling_{part}", df, "csv")
        for v, g in df.groupby("vehicle", sort=False):
            if part == "batteries":
                t = g.pivot_table(index="batteries", columns="signalling", values="recovered_pct_of_braking")
                t = t.rename(columns={False: "without", True: "with"})
                p = g.pivot_table(index="batteries", columns="signalling", values="planned_recovered_pct_of_braking")
                t = t.join(p.rename(columns={False: "planned_without", True: "planned_with"}))
                who = g["planned_train"].iloc[0]
                figs.append(bars_png(t.rename(index=lambda n: f"{n} battery" if n == 1 else f"{n} batteries"),
                                     [("without", "all braking, without signalling"),
                                      ("with", "all braking, with signalling"),
                                      ("planned_without", f"planned braking ({who}), without signalling"),
                                      ("planned_with", f"planned braking ({who}), with signalling")],
                                     out / f"signalling_batteries_{v}.png", "recovered / braking work [%]",
                                     f"{v}: recovered energy with and without signalling (Figs 4.42-4.43)"))
                for n, h in g.groupby("batteries"):
                    w, s = h[~h["signalling"]].iloc[0], h[h["signalling"]].iloc[0]
                    typer.echo(f"{v} batteries {n}: recovered {w['recovered_pct_of_braking']:.1f} % of the braking "
                               f"work without signalling, {s['recovered_pct_of_braking']:.1f} % with; of the planned "
                               f"braking ({who}) {w['planned_recovered_pct_of_braking']:.1f} % and "
                               f"{s['planned_recovered_pct_of_braking']:.1f} %")
            elif part == "emergency":
                series = {f"{r} ({h['route_km'].iloc[0]:.0f} km)": (h["interventions"].to_numpy(),
                                                                    h["saved_kwh"].to_numpy())
                          for r, h in g.groupby("route", sort=False)}
                figs.append(lines_png(series, out / f"signalling_emergency_{v}.png", "emergency interventions",
                                      "saved energy [kWh]", f"{v}: saved energy (Figs 4.47-4.48)"))
                for r, h in g.groupby("route", sort=False):
                    typer.echo(f"{v} {r} route: saved " + ", ".join(
                        f"{x.saved_kwh:.0f}" for x in h.itertuples()) + " kWh with " + ", ".join(
                        str(x) for x in h["interventions"]) + " emergency interventions")
            else:
                t = g.set_index("handled_by")
                figs.append(bars_png(t, [("traction_kwh", "traction"), ("regen_to_line_kwh", "recovered"),
                                         ("rheostat_kwh", "rheostat"), ("pneumatic_brake_kwh", "pneumatic brake"),
                                         ("line_losses_kwh", "line losses")],
                                     out / f"signalling_slowdown_{v}.png", "energy [kWh]",
                                     f"{v}: a sudden slowdown (Figs 4.44-4.46)"))
                for x in g.itertuples():
                    typer.echo(f"{v} slowdown by {x.handled_by}: {x.service_interventions} service and "
                               f"{x.emergency_interventions} emergency interventions; traction "
                               f"{x.traction_kwh:.0f} kWh, recovered {x.regen_to_line_kwh:.1f} kWh, pneumatic "
                               f"{x.pneumatic_brake_kwh:.0f} kWh")
                typer.echo(sg.slowdown_verdict(v, t))
    tables = [out / f"signalling_{p}.csv" for p in ("batteries", "emergency", "slowdown")
              if (out / f"signalling_{p}.csv").is_file()]
    typer.echo(f"{len(cases)} runs in {time.perf_counter() - t0:.1f} s on {runner.describe()}: "
               + ", ".join(str(f) for f in [*tables, *figs]))


def _ints(text: str, option: str, lo: int, hi: int) -> list[int]:
    try:
        vals = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise InputError(Problem(option, "", f"expected a comma list of integers, got {text!r}")) from None
    if not vals or any(not lo <= v <= hi for v in vals):
        raise InputError(Problem(option, "", f"expected integers in {lo}..{hi}, got {text!r}"))
    return vals


@app.command("contingency")
@writes_output_dir("study contingency")
def contingency(
    scenario: Annotated[Path, typer.Argument(help="scenario file (a line with a DC network)")],
    out: Annotated[Path, typer.Option(help="output directory")] = Path("out/contingency"),
    workers: Annotated[int, typer.Option(help="local worker processes")] = 1,
    scheduler: Annotated[str | None, typer.Option(help="Dask scheduler tcp://HOST:PORT to run the cases on")] = None,
    dask_local: Annotated[bool, typer.Option(help="start a Dask LocalCluster of --workers processes")] = False,
    dt: Annotated[float | None, typer.Option("--dt", help="time step [s], overrides the scenario's dt_s")] = None,
) -> None:
    """N-1 contingency: the scenario with each substation out in turn (whole run), against all in service.

    Writes contingency.csv (one row per case: lowest pantograph voltage, train-time below Umin1, curtailed
    energy, largest substation peak, delays against the base run), contingency.json, contingency.png and
    contingency.html. Cases are cached in OUT/cache: a rerun computes only what is missing.

    Example: railnet study contingency timetables/thesis/etr1000_oneway_sim1.yaml --out out/n1 --workers 2
    """
    from railnet.analysis.supply_quality import UMIN1_3KV_V
    from railnet.io.writers import write_json, write_table
    from railnet.studies import contingency as cg
    from railnet.sweep import SweepError

    t0 = time.perf_counter()
    try:
        _out_dir(out)
        if workers < 1:
            raise InputError(Problem("--workers", "", f"must be at least 1, got {workers}"))
        df = cg.contingency_study(scenario, workers=workers, scheduler=scheduler, dask_local=dask_local,
                                  cache_dir=out / "cache", dt_s=dt)
    except InputError as exc:
        _fail(exc)
    except SweepError as exc:
        _fail(InputError(Problem("--scheduler" if scheduler else "--workers", "", str(exc))))
    lines = cg.summary_lines(df, UMIN1_3KV_V)
    write_table(out / "contingency", df, "csv")
    write_json(out / "contingency.json", {"scenario": str(scenario), "umin1_v": UMIN1_3KV_V, "findings": lines,
                                          "cases": df.astype(object).where(df.notna(), None).to_dict("records")})
    fig = cg.figure_png(df, out / "contingency.png", UMIN1_3KV_V)
    cg.report_html(df, out / "contingency.html", str(scenario), lines, fig.name)
    for line in lines:
        typer.echo(line)
    files = [out / "contingency.csv", out / "contingency.json", fig, out / "contingency.html"]
    typer.echo(f"{len(df)} cases in {time.perf_counter() - t0:.1f} s: " + ", ".join(str(f) for f in files))


@app.command("delays")
@writes_output_dir("study delays")
def delays(
    scenario: Annotated[Path, typer.Argument(help="scenario file (runs or a timetable; its delays: block, if any)")],
    runs: Annotated[int, typer.Option(help="Monte-Carlo runs (each one seeded run of the delay model)")] = 20,
    seed: Annotated[int, typer.Option(help="seed of the runs: run k draws from SeedSequence([SEED, k])")] = 0,
    out: Annotated[Path, typer.Option(help="output directory")] = Path("out/delays"),
    saving: Annotated[bool, typer.Option(
        help="also run every draw without lineside storage: the distribution of the storage's saving")] = False,
    dt: Annotated[float | None, typer.Option("--dt", help="time step [s], overrides the scenario's dt_s")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print only the JSON object (delays.json)")] = False,
    workers: Workers = 1,
    scheduler: Scheduler = None,
    dask_local: DaskLocal = False,
    cache: Cache = True,
) -> None:
    """Operations with delays: RUNS seeded Monte-Carlo runs of the scenario under its delay model (the scenario's
    delays: block; without one, 30 % of services delayed at entry and 30 % of stops extended, each exponential
    with a 2 min mean), beside its deterministic run.

    Writes delays_runs.csv (one row per run), delays_drawn.csv (the delays drawn: which service got how much),
    delays_services.csv (per run and service: injected, terminus and knock-on delay), delays_summary.csv (per
    figure: deterministic value, mean with its 95 % confidence interval, P5/P50/P95), delays.json,
    delays_histograms.png, delays_power_fan.png and delays.html. The same seed gives the same study.

    Example: railnet study delays timetables/direttissima_peak.yaml --runs 50 --seed 1 --workers 2
    """
    import json

    from railnet.io.writers import write_json, write_table
    from railnet.studies.delays import report as rp
    from railnet.studies.delays.study import delays_study

    t0 = time.perf_counter()
    try:
        _out_dir(out)
        if dt is not None and not (0 < dt <= 10):
            raise InputError(Problem("--dt", "", f"must be in (0, 10] s, got {dt}"))
        runner = _runner(out, workers, scheduler, dask_local, cache)
        if as_json:
            runner = Runner(workers=runner.workers, scheduler=runner.scheduler, dask_local=runner.dask_local,
                            cache_dir=runner.cache_dir, progress=False)
        st = delays_study(scenario, runs, seed, runner, without_storage=saving, dt_s=dt)
    except InputError as exc:
        _fail(exc)
    write_table(out / "delays_runs", st.runs, "csv")
    write_table(out / "delays_drawn", st.drawn, "csv")
    write_table(out / "delays_services", st.services, "csv")
    write_table(out / "delays_summary", st.summary, "csv")
    doc = st.as_dict()
    write_json(out / "delays.json", doc)
    figs = [rp.histograms_png(st, out / "delays_histograms.png"), rp.fan_png(st, out / "delays_power_fan.png")]
    rp.report_html(st, out / "delays.html", [f.name for f in figs])
    if as_json:
        typer.echo(json.dumps(doc, indent=1))
        return
    for line in rp.findings(st):
        typer.echo(line)
    files = [out / f"delays_{n}.csv" for n in ("runs", "drawn", "services", "summary")]
    typer.echo(f"{runs} runs and the deterministic one in {time.perf_counter() - t0:.1f} s on {runner.describe()}: "
               + ", ".join(str(f) for f in [*files, out / "delays.json", *figs, out / "delays.html"]))


@app.command("supply")
@writes_output_dir("study supply")
def supply(
    scenario: Annotated[Path, typer.Argument(help="scenario file (a line with a DC network and electrical.ratings)")],
    out: Annotated[Path, typer.Option(help="output directory")] = Path("out/supply"),
    n_1: Annotated[bool, typer.Option("--n-1", help="also run each substation out for the whole run (N-1)")] = False,
    groups_out: Annotated[list[str] | None, typer.Option(
        "--groups-out", help="also run with one transformer + rectifier group out at this substation "
                             "(repeatable; one case each)")] = None,
    workers: Workers = 1,
    scheduler: Scheduler = None,
    dask_local: DaskLocal = False,
    cache: Cache = False,
    dt: Annotated[float | None, typer.Option("--dt", help="time step [s], overrides the scenario's dt_s")] = None,
) -> None:
    """Supply adequacy: run the scenario and check it against the line's ratings and protection (docs/supply.md).

    Writes adequacy.json (every case's findings and sections), substations.csv (rating use per case),
    protection.csv (the discrimination check), conductors.csv (contact-line loading), metering.csv (15-min energy
    of the base run) and adequacy.html.

    Example: railnet study supply timetables/direttissima_peak.yaml --out out/supply --groups-out SSE01
    """
    from railnet.io.writers import write_json, write_table
    from railnet.studies import supply as sup
    from railnet.studies.common import run_study_cases

    t0 = time.perf_counter()
    try:
        _out_dir(out)
        if dt is not None and not 0 < dt <= 10:
            raise InputError(Problem("--dt", "", f"must be in (0, 10] s, got {dt}"))
        runner = _runner(out, workers, scheduler, dask_local, cache)
        cs = sup.cases(scenario, list(groups_out or []), n_1, dt)
        results = run_study_cases(sup.supply_case, cs, runner, "supply cases")
    except InputError as exc:
        _fail(exc)
    labels = [c["label"] for c in cs]
    lines = [x for lab, r in zip(labels, results, strict=True) for x in sup.case_lines(lab, r)]
    written = []
    for name, df in sup.tables(labels, results).items():
        written.append(write_table(out / name, df, "csv"))
    write_json(out / "adequacy.json", {"scenario": str(scenario), "findings": lines,
                                       "cases": [{"case": lab, **{k: v for k, v in r.items() if k != "metering"}}
                                                 for lab, r in zip(labels, results, strict=True)]})
    written.append(out / "adequacy.json")
    written.append(sup.report_html(out / "adequacy.html", str(scenario), labels, results))
    for line in lines:
        typer.echo(line)
    typer.echo(f"{len(cs)} case(s) in {time.perf_counter() - t0:.1f} s: " + ", ".join(str(f) for f in written))
