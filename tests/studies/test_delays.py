"""The delays study (issue 24): seeded draws, their application before the engine, the study's distributions,
resume from the cache, propagation through signalling, and bad input."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from conftest import LEVEL_LINE, SIMPLE_VEHICLE
from typer.testing import CliRunner

import railnet
from railnet.errors import InputError
from railnet.model.delays import DelayDistribution, DelayModel
from railnet.studies.common import Runner
from railnet.studies.delays.case import delays_case, run_figures
from railnet.studies.delays.draw import Perturbation, apply, sample, sampler
from railnet.studies.delays.stats import mean_ci
from railnet.studies.delays.study import delays_study
from railnet.sweep import ResultCache

ROOT = Path(__file__).parents[2]
QUIET = Runner(progress=False)


def _level(tmp: Path, delays: dict | None = None, every: str = "6 min", until: str = "07:18") -> str:
    """Three services A -> B -> C on the level line (ideal supply), 6 min apart, about 6 % running supplement."""
    (tmp / "line.yaml").write_text(yaml.safe_dump(LEVEL_LINE))
    (tmp / "vehicle.yaml").write_text(yaml.safe_dump(SIMPLE_VEHICLE))
    scn = {"name": "dl", "topology": "line.yaml", "dt_s": 1.0, "power": {"supply": "ideal"},
           "vehicles": {"v": {"file": "vehicle.yaml"}},
           "timetable": {"patterns": [{"id": "S", "vehicle": "v", "route": "1", "every": every, "from": "07:00",
                                       "until": until, "stops": [
                                           {"stop": "A", "departure": "0:00"},
                                           {"stop": "B", "arrival": "0:07", "departure": "0:08", "min_dwell_s": 30},
                                           {"stop": "C", "arrival": "0:16:30"}]}]}}
    if delays is not None:
        scn["delays"] = delays
    p = tmp / "scn.yaml"
    p.write_text(yaml.safe_dump(scn, sort_keys=False))
    return str(p)


def test_same_seed_same_draws_different_seeds_differ(tmp_path):
    scn = railnet.load_scenario(_level(tmp_path))
    smp = sampler(scn)
    a, b, c = smp.draw(scn, 7, 3), smp.draw(scn, 7, 3), smp.draw(scn, 8, 3)
    assert np.array_equal(a.entry_s, b.entry_s)
    assert all(np.array_equal(x, y) for x, y in zip(a.dwell_s, b.dwell_s, strict=True))
    assert not (np.array_equal(a.entry_s, c.entry_s) and all(np.array_equal(x, y)
                                                             for x, y in zip(a.dwell_s, c.dwell_s, strict=True)))
    assert a.rows(smp.model) == b.rows(smp.model)


def test_exponential_sample_mean_within_its_confidence_interval_and_probability_holds():
    mean_s, n = 120.0, 20_000
    d = DelayDistribution(distribution="exponential", probability=1.0, mean_s=mean_s)
    x = sample(d, np.random.default_rng(np.random.SeedSequence([11, 0])), n, None)
    m, lo, hi = mean_ci(x)
    assert lo <= mean_s <= hi and hi - lo < 0.1 * mean_s
    part = DelayDistribution(distribution="exponential", probability=0.3, mean_s=mean_s)
    y = sample(part, np.random.default_rng(5), n, None)
    share = float(np.mean(y > 0))
    assert abs(share - 0.3) < 4 * math.sqrt(0.3 * 0.7 / n)
    ln = DelayDistribution(distribution="lognormal", probability=1.0, mean_s=60.0, sigma=0.5)
    _, lo, hi = mean_ci(sample(ln, np.random.default_rng(3), n, None))
    assert lo <= 60.0 <= hi


def test_zero_delay_model_is_the_deterministic_run(tmp_path):
    path = _level(tmp_path, delays={"entry": {"distribution": "none"}, "dwell": {"probability": 0.0}})
    scn = railnet.load_scenario(path)
    smp = sampler(scn)
    assert smp.model.is_zero
    p = smp.draw(scn, 1, 0)
    assert apply(scn, p, smp.model) is scn
    res = railnet.simulate(scn)
    ref = run_figures(res, [r.id for r in scn.spec.runs], np.zeros(len(scn.spec.runs)))
    got = delays_case({"scenario": path, "seed": 1, "run": 0, "delays": None})
    got.pop("drawn")
    assert json.dumps(got, sort_keys=True) == json.dumps(ref, sort_keys=True)


def test_applied_delays_shift_departures_and_extend_dwells(tmp_path):
    path = _level(tmp_path)
    scn = railnet.load_scenario(path)
    n = len(scn.spec.runs)
    p = Perturbation(0, 0, np.array([90.0, 0.0, 0.0]), [np.array([0.0]), np.array([45.0]), np.array([0.0])],
                     np.full(n, np.nan), np.full(n, np.nan), (), tuple(r.id for r in scn.spec.runs),
                     (("B",),) * n)
    moved = apply(scn, p, DelayModel())
    assert moved.spec.runs[0].depart_s == scn.spec.runs[0].depart_s + 90.0
    assert moved.spec.runs[1].profile.stops[0].dwell_s == 60.0 + 45.0  # scheduled dwell 60 s + extension
    assert scn.spec.runs[0].depart_s == 7 * 3600.0  # the original is untouched
    st = railnet.simulate(moved).stops
    arr = st[st["scheduled_arrival_s"].notna()].groupby("service_id")["delay_s"].apply(list)
    assert arr.iloc[0][0] > 0  # S_0700 reaches B late
    s1 = st[st["service_id"] == scn.spec.runs[1].id]
    dep_b = s1[s1["stop"] == "B"]
    assert float(dep_b["actual_departure_s"].iloc[0] - dep_b["actual_arrival_s"].iloc[0]) >= 105.0 - 1.0


def test_same_seed_same_study_different_seed_differs(tmp_path):
    path = _level(tmp_path, delays={"entry": {"probability": 0.6, "mean_s": 100},
                                    "dwell": {"probability": 0.5, "distribution": "lognormal", "mean_s": 40},
                                    "driver": {"braking_deceleration_mps2": [0.6, 0.8]}})
    a = delays_study(path, 3, 42, QUIET)
    b = delays_study(path, 3, 42, QUIET)
    c = delays_study(path, 3, 43, QUIET)
    for x, y in ((a.runs, b.runs), (a.drawn, b.drawn), (a.summary, b.summary), (a.services, b.services)):
        pd.testing.assert_frame_equal(x, y, check_exact=True)
    assert np.array_equal(a.fan_mw, b.fan_mw, equal_nan=True)
    assert not a.drawn.equals(c.drawn) and not a.runs.equals(c.runs)
    assert set(a.drawn["kind"]) >= {"entry", "braking_deceleration"}
    s = a.summary.set_index("metric")
    assert s.loc["mean_delay_s", "mean"] > s.loc["mean_delay_s", "deterministic"]  # the delays show


def test_killed_study_resumes_with_the_same_distributions(tmp_path):
    path = _level(tmp_path)
    cache = tmp_path / "cache"
    whole = delays_study(path, 4, 5, Runner(cache_dir=cache, progress=False))
    store = ResultCache(cache)
    keys = store.keys()
    assert len(keys) == 5
    for k in keys[:3]:  # as if the study had been killed before these cases were written
        store.path(k).unlink()
    again = delays_study(path, 4, 5, Runner(cache_dir=cache, progress=False))
    pd.testing.assert_frame_equal(whole.summary, again.summary, check_exact=True)
    pd.testing.assert_frame_equal(whole.drawn, again.drawn, check_exact=True)
    assert len(store.keys()) == 5


def _direttissima_pair(tmp: Path) -> str:
    scn = {"name": "pair", "topology": str(ROOT / "topologies" / "direttissima.yaml"), "dt_s": 1.0,
           "signalling": {"enabled": True},
           "vehicles": {"etr1000": {"file": "etr1000", "supply_system": "3kV_DC", "traction_power_kw": 9800}},
           "timetable": {"patterns": [{"id": "FR", "vehicle": "etr1000", "route": "1", "every": "4 min",
                                       "from": "07:00", "until": "07:05", "stops": [
                                           {"stop": "Firenze SMN", "departure": "0:00"},
                                           {"stop": "Roma Tiburtina", "arrival": "1:11:00", "departure": "1:13:00"},
                                           {"stop": "Roma Termini", "arrival": "1:17:00"}]}]}}
    p = tmp / "pair.yaml"
    p.write_text(yaml.safe_dump(scn, sort_keys=False))
    return str(p)


def test_delayed_leader_delays_its_follower_through_signalling(tmp_path):
    scn = railnet.load_scenario(_direttissima_pair(tmp_path))
    ids = tuple(r.id for r in scn.spec.runs)
    assert len(ids) == 2
    base = run_figures(railnet.simulate(scn), list(ids), np.zeros(2))
    assert base["knock_on_total_s"] == 0.0
    # the leader leaves its origin 3 min late and stands 3 min longer at Roma Tiburtina: 1 min ahead of its follower
    p = Perturbation(0, 0, np.array([180.0, 0.0]), [np.array([180.0]), np.array([0.0])], np.full(2, np.nan),
                     np.full(2, np.nan), (), ids, (("Roma Tiburtina",),) * 2)
    late = run_figures(railnet.simulate(apply(scn, p, DelayModel())), list(ids), p.injected_s())
    leader, follower = late["services"]
    assert follower["injected_s"] == 0.0 and follower["knock_on_s"] > 30.0  # delayed by the leader alone
    assert late["knock_on_total_s"] >= follower["knock_on_s"]
    assert late["mean_delay_s"] > base["mean_delay_s"]


def _cli(*args: str):
    from cli import app

    return CliRunner().invoke(app, list(args))


@pytest.mark.parametrize("delays, field", [
    ({"entry": {"mean_s": -5}}, "delays.entry.mean_s"),
    ({"entry": {"probability": 1.5}}, "delays.entry.probability"),
    ({"dwell": {"sigma": ".nan", "distribution": "lognormal"}}, "delays.dwell.sigma"),
    ({"driver": {"braking_deceleration_mps2": [0.9, 0.5]}}, "delays.driver.braking_deceleration_mps2"),
    ({"disturbances": [{"kind": "substation_out", "substation": "X"}]}, "delays.disturbances[0].substation"),
    ({"disturbances": [{"kind": "speed_restriction", "track": "1", "from_km": 2, "to_km": 3, "speed_kmh": 60}]},
     "delays.disturbances[0]"),
])
def test_bad_delay_model_names_the_field(tmp_path, delays, field):
    path = _level(tmp_path, delays=delays)
    if delays.get("dwell", {}).get("sigma") == ".nan":
        text = Path(path).read_text().replace("'.nan'", ".nan")
        Path(path).write_text(text)
    r = _cli("study", "delays", path, "--runs", "1", "--out", str(tmp_path / "out"))
    assert r.exit_code == 2 and "Traceback" not in r.output
    assert field in r.output, r.output


@pytest.mark.parametrize("content, where", [("delay_s\n", "no rows"), ("delay_s\n12\nabc\n", "line 3.delay_s"),
                                            ("delay_s\n-4\n", "line 2.delay_s"), ("other\n1\n", "no column")])
def test_bad_empirical_csv(tmp_path, content, where):
    (tmp_path / "obs.csv").write_text(content)
    path = _level(tmp_path, delays={"entry": {"distribution": "empirical", "csv": "obs.csv"}})
    r = _cli("study", "delays", path, "--runs", "1", "--out", str(tmp_path / "out"))
    assert r.exit_code == 2 and "Traceback" not in r.output and "obs.csv" in r.output
    assert where in r.output, r.output


def test_empirical_draws_are_observations(tmp_path):
    (tmp_path / "obs.csv").write_text("delay_s\n30\n90\n")
    path = _level(tmp_path, delays={"entry": {"distribution": "empirical", "csv": "obs.csv", "probability": 1}})
    scn = railnet.load_scenario(path)
    p = sampler(scn).draw(scn, 3, 0)
    assert set(p.entry_s) <= {30.0, 90.0}
    with pytest.raises(InputError):
        sampler(scn, DelayModel.model_validate({"entry": {"distribution": "empirical", "csv": "missing.csv"}}))


@pytest.mark.parametrize("args, option", [(["--runs", "0"], "--runs"), (["--seed", "1.5"], "--seed"),
                                          (["--seed", "-3"], "--seed"), (["--workers", "0"], "--workers")])
def test_bad_options(tmp_path, args, option):
    r = _cli("study", "delays", _level(tmp_path), *args, "--out", str(tmp_path / "out"))
    assert r.exit_code == 2 and "Traceback" not in r.output and option in r.output, r.output


def test_cli_writes_the_study_and_json(tmp_path):
    out = tmp_path / "out"
    r = _cli("study", "delays", _level(tmp_path), "--runs", "3", "--seed", "2", "--out", str(out), "--json")
    assert r.exit_code == 0, r.output
    doc = json.loads(r.output)
    assert doc["runs"] == 3 and doc["seed"] == 2
    fig = doc["figures"]["mean_delay_s"]
    assert {"mean", "ci_low", "ci_high", "p5", "p50", "p95", "deterministic"} <= set(fig)
    for f in ("delays_runs.csv", "delays_drawn.csv", "delays_services.csv", "delays_summary.csv", "delays.json",
              "delays_histograms.png", "delays_power_fan.png", "delays.html"):
        assert (out / f).is_file(), f
    drawn = pd.read_csv(out / "delays_drawn.csv")
    assert list(drawn.columns) == ["run", "seed", "service_id", "kind", "stop", "value", "unit"]


def test_disturbances_happen_with_their_probability_and_act(tmp_path):
    from tiny_line import scenario

    path = scenario(tmp_path)
    doc = yaml.safe_load(Path(path).read_text())
    doc["delays"] = {"disturbances": [{"kind": "substation_out", "substation": "SB", "probability": 1.0},
                                      {"kind": "substation_out", "substation": "SC", "probability": 0.0}]}
    Path(path).write_text(yaml.safe_dump(doc))
    scn = railnet.load_scenario(path)
    smp = sampler(scn)
    p = smp.draw(scn, 1, 0)
    assert p.disturbances == (True, False)
    moved = apply(scn, p, smp.model)
    assert [o.substation for o in moved.spec.outages] == ["SB"]
    out = delays_case({"scenario": path, "seed": 1, "run": 0, "delays": None})
    det = delays_case({"scenario": path, "seed": None, "run": None, "delays": None})
    assert out["min_pantograph_voltage_v"] < det["min_pantograph_voltage_v"]  # SB out: the trains see less
    assert [d["kind"] for d in out["drawn"]] == ["disturbance[0] substation_out"]


def test_speed_restriction_disturbance_slows_the_trains(tmp_path):
    path = _direttissima_pair(tmp_path)
    doc = yaml.safe_load(Path(path).read_text())
    doc["delays"] = {"disturbances": [{"kind": "speed_restriction", "track": "1", "from_km": 60, "to_km": 70,
                                       "speed_kmh": 80, "from_s": "06:00", "probability": 1.0}]}
    Path(path).write_text(yaml.safe_dump(doc, sort_keys=False))
    out = delays_case({"scenario": path, "seed": 2, "run": 0, "delays": None})
    det = delays_case({"scenario": path, "seed": None, "run": None, "delays": None})
    late = {s["service_id"]: s["terminus_delay_s"] for s in out["services"]}
    base = {s["service_id"]: s["terminus_delay_s"] for s in det["services"]}
    assert all(late[k] > base[k] + 30.0 for k in base)
    assert all(s["knock_on_s"] > 30.0 for s in out["services"])  # a disturbance is delay nobody brought along
    bad = dict(doc, delays={"disturbances": [{"kind": "speed_restriction", "track": "1", "from_km": 600,
                                              "to_km": 700, "speed_kmh": 80}]})
    Path(path).write_text(yaml.safe_dump(bad, sort_keys=False))
    with pytest.raises(InputError, match="from_km"):
        sampler(railnet.load_scenario(path))


def test_saving_needs_storage(tmp_path):
    r = _cli("study", "delays", _level(tmp_path), "--runs", "1", "--saving", "--out", str(tmp_path / "out"))
    assert r.exit_code == 2 and "--saving" in r.output and "Traceback" not in r.output, r.output


def test_saving_is_paired_run_by_run(tmp_path):
    from tiny_line import scenario

    from railnet.studies.common import thesis_battery_doc

    path = scenario(tmp_path)
    doc = yaml.safe_load(Path(path).read_text())
    doc["storage"] = [thesis_battery_doc("BAT_SB", "SB", 0.0)]
    doc["delays"] = {"entry": {"probability": 1.0, "mean_s": 30.0}}
    Path(path).write_text(yaml.safe_dump(doc))
    st = delays_study(path, 3, 4, QUIET, without_storage=True)
    assert "saving_kwh" in st.runs.columns
    assert st.deterministic["saving_kwh"] > 0
    for k in range(3):
        r = delays_case({"scenario": path, "seed": 4, "run": k, "delays": None, "without_storage": True})
        assert r["saving_kwh"] == st.runs["saving_kwh"][k]
        assert r["saving_kwh"] == pytest.approx(r["substations_net_without_storage_kwh"] - r["substations_net_kwh"])
