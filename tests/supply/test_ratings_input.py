"""Bad ratings input (issue 23): zero, negative and NaN ratings, an unknown duty class, unknown ids are errors
naming the field; a breaker setting below the largest train current is a warning with the figure."""

from __future__ import annotations

import copy

import pytest
import yaml

from railnet.errors import InputError
from railnet.io.loader import load_topology
from railnet.supply.protection import setting_warnings

LINE = {
    "name": "rated", "length_km": 20.0, "tracks": [{"id": "1"}, {"id": "2"}],
    "electrical": {"contact_line_ohm_per_km": 0.05,
                   "substations": [{"id": "SA", "km": 0.0, "voltage_v": 3600, "resistance_ohm": 0.1},
                                   {"id": "SB", "km": 20.0, "voltage_v": 3600, "resistance_ohm": 0.1}],
                   "ratings": {"substations": {"default": {"groups": [{"count": 2, "rated_power_kw": 5400,
                                                                        "duty_class": "VI"}]}},
                               "breakers": [{"setting_a": 4000}, {"substation": "SB", "track": "2",
                                                                  "setting_a": 3000}],
                               "conductor_types": {"CL540": {"continuous_a": 2400, "short_time_a": 3600}},
                               "conductors": [{"type": "CL540"}]}},
}


def _load(tmp_path, edit=None):
    data = copy.deepcopy(LINE)
    if edit:
        edit(data["electrical"]["ratings"])
    p = tmp_path / "line.yaml"
    p.write_text(yaml.safe_dump(data))
    return load_topology(str(p))


def _problem(tmp_path, edit) -> str:
    with pytest.raises(InputError) as e:
        _load(tmp_path, edit)
    return "\n".join(str(p) for p in e.value.problems)


def _group(**kw):
    def edit(r):
        r["substations"]["default"]["groups"][0].update(kw)
    return edit


def test_valid_ratings_load(tmp_path):
    r = _load(tmp_path).line.electrical.ratings
    assert r.rating_of("SA").groups[0].rated_power_kw == 5400
    assert r.breaker_setting_a("SA", "1") == 4000 and r.breaker_setting_a("SB", "2") == 3000
    assert r.conductor_at("1", 10.0) == "CL540"


@pytest.mark.parametrize(("edit", "field", "text"), [
    (_group(rated_power_kw=0), "substations.default.groups[0].rated_power_kw", "must be within (0, 1e+06] kW, got 0"),
    (_group(rated_power_kw=-5400), "groups[0].rated_power_kw", "got -5400"),
    (_group(rated_power_kw=float("nan")), "groups[0].rated_power_kw", "NaN"),
    (_group(duty_class="VII"), "groups[0].duty_class", "unknown duty class 'VII', expected one of"),
    (_group(load_loss_kw=-1), "groups[0].load_loss_kw", "got -1"),
    (lambda r: r["breakers"][0].update(setting_a=0), "ratings.breakers[0].setting_a", "got 0"),
    (lambda r: r["breakers"][1].update(substation="SX"), "ratings.breakers[1].substation",
     "unknown substation 'SX'"),
    (lambda r: r["substations"].update(SX=r["substations"]["default"]), "ratings.substations.SX",
     "unknown substation 'SX'"),
    (lambda r: r["conductors"][0].update(type="CL999"), "ratings.conductors[0].type", "unknown conductor type"),
    (lambda r: r["conductor_types"]["CL540"].update(short_time_a=1000), "conductor_types.CL540.short_time_a",
     "must be >= continuous_a"),
    (lambda r: r["substations"]["default"].update(groups_out=2), "substations.default.groups_out",
     "must be below the number of groups (2)"),
])
def test_bad_ratings_name_the_field(tmp_path, edit, field, text):
    msg = _problem(tmp_path, edit)
    assert field in msg and text in msg and "electrical.ratings" in msg, msg


def test_breaker_below_the_largest_train_current_is_a_warning_with_the_figure(tmp_path):
    r = _load(tmp_path).line.electrical.ratings
    w = setting_warnings(r, {"1": (3500.0, "FR_0700", 900.0), "2": (3600.0, "FRR_0700", 1200.0)})
    assert len(w) == 1  # breakers[1] (3000 A, SB track 2) is below 3600 A; breakers[0] (4000 A) is not
    assert w[0].startswith("electrical.ratings.breakers[1].setting_a: warning: 3000 A")
    assert "3600 A" in w[0] and "FRR_0700" in w[0]
